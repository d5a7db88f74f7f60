#include <gtest/gtest.h>

#include "core/scenario/session.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;

TEST(Session, DigestNamesTheScenarioNotTheHost) {
  const Scenario a = test::paper_scenario("fig6_regulation.yaml");
  const Scenario b = test::paper_scenario("fig6_regulation.yaml", {std::string("network.profile=") + DOBLAB_SOURCE_DIR + "/config/dds/loopback.xml", "output.dir=/tmp/x"});
  const Scenario c = test::paper_scenario("fig6_regulation.yaml", {"controller.dob.bandwidth=1000.5"});
  EXPECT_EQ(canonical_text(a), canonical_text(b));  // per-host keys are left out
  EXPECT_EQ(digest_of(canonical_text(a)), digest_of(canonical_text(b)));
  EXPECT_NE(digest_of(canonical_text(a)), digest_of(canonical_text(c)));
  EXPECT_EQ(digest_of(canonical_text(a)).size(), 16u);
  EXPECT_EQ(digest_of(""), "cbf29ce484222325");  // FNV-1a 64 offset basis
  EXPECT_EQ(digest_of("a"), "af63dc4c8601ec8c");  // FNV-1a 64 of "a"
  const auto d = first_difference(canonical_text(a), canonical_text(c));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->key, "controller.dob.bandwidth");
  EXPECT_EQ(d->ours, "1000.0");
  EXPECT_EQ(d->theirs, "1000.5");
  EXPECT_FALSE(first_difference(canonical_text(a), canonical_text(b)));
  const Scenario e = test::paper_scenario("fig6_regulation.yaml", {"sample_time=0.0002"});
  EXPECT_EQ(first_difference(canonical_text(a), canonical_text(e))->key, "sample_time");
}

TEST(Session, RunIdsAndPartitions) {
  EXPECT_EQ(run_id_text(0x1234abcdULL), "000000001234abcd");
  EXPECT_EQ(parse_run_id("1234ABCD"), 0x1234abcdULL);
  EXPECT_FALSE(parse_run_id("0"));
  EXPECT_FALSE(parse_run_id(""));
  EXPECT_FALSE(parse_run_id("12345678901234567"));  // 17 digits
  EXPECT_FALSE(parse_run_id("12g4"));
  EXPECT_EQ(partition_of(0xffULL), "doblab.00000000000000ff");
  const std::uint64_t a = new_run_id(), b = new_run_id();
  EXPECT_NE(a, 0u);
  EXPECT_NE(a, b);
}

TEST(Session, PeerTagsRoundTripAndStrangersAreNotTags) {
  const PeerTag t{"controller", 0xfeedULL, "0123456789abcdef"};
  const std::string text = encode_tag(t);
  EXPECT_EQ(text, "doblab/1;role=controller;run=000000000000feed;digest=0123456789abcdef");
  const auto back = decode_tag(text);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->role, "controller");
  EXPECT_EQ(back->run_id, 0xfeedULL);
  EXPECT_EQ(back->digest, "0123456789abcdef");
  EXPECT_FALSE(decode_tag(""));
  EXPECT_FALSE(decode_tag("rti;role=plant"));
  EXPECT_FALSE(decode_tag("doblab/1;role=plant"));            // no run
  EXPECT_FALSE(decode_tag("doblab/1;role=plant;run=0"));      // run 0 is no run
  EXPECT_FALSE(decode_tag("doblab/1;role=plant;run=zz"));
  EXPECT_FALSE(decode_tag("doblab/1;garbage"));
}
