// doblab sweep --shard I/N and --merge (the real binary): three slices joined equal the unsharded
// sweep (points, boundaries with their refinement, sweep.csv); a missing slice or a slice of
// another sweep is refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/unit/test_support.hpp"

TEST(SweepShard, ThreeSlicesMergedEqualTheUnshardedSweep) {
  doblab::test::TempDir d;
  const std::string bin = doblab::test::doblab_bin() + " sweep " + doblab::test::kFig5 +
                          " --grid controller.dob.bandwidth=200:2500:7 --grid controller.pd.kd=100:400:3"
                          " --refine controller.dob.bandwidth --jobs 1";
  ASSERT_EQ(doblab::test::run_command(bin + " --out " + d.str() + "/all").exit_code, 0);
  std::string merge = doblab::test::doblab_bin() + " sweep --merge";
  for (int i = 1; i <= 3; ++i) {
    const auto r = doblab::test::run_command(bin + " --shard " + std::to_string(i) + "/3 --out " + d.str() + "/s" + std::to_string(i));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = nlohmann::json::parse(doblab::test::read_text(d.str() + "/s" + std::to_string(i) + "/sweep.json"));
    EXPECT_EQ(j["points"].size(), 7u);
    EXPECT_EQ(j["points"][0]["index"], i - 1);
    merge += " " + d.str() + "/s" + std::to_string(i);
  }
  const auto missing = doblab::test::run_command(doblab::test::doblab_bin() + " sweep --merge " + d.str() + "/s1 " + d.str() +
                                                 "/s3 --out " + d.str() + "/m");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("2 of the 3 shards given"), std::string::npos) << missing.output;
  const auto merged = doblab::test::run_command(merge + " --out " + d.str() + "/merged");
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  const auto a = nlohmann::json::parse(doblab::test::read_text(d.str() + "/all/sweep.json"));
  const auto b = nlohmann::json::parse(doblab::test::read_text(d.str() + "/merged/sweep.json"));
  EXPECT_EQ(a["points"], b["points"]);
  ASSERT_EQ(a["boundaries"].size(), 3u);
  EXPECT_EQ(a["boundaries"], b["boundaries"]);  // the observed refinement too
  EXPECT_TRUE(a["boundaries"][0]["observed"].is_number());
  EXPECT_EQ(doblab::test::read_text(d.str() + "/all/sweep.csv"), doblab::test::read_text(d.str() + "/merged/sweep.csv"));
  // a slice of another sweep (another grid) is refused
  ASSERT_EQ(doblab::test::run_command(doblab::test::doblab_bin() + " sweep " + doblab::test::kFig5 +
                                      " --grid controller.dob.bandwidth=200:2500:5 --shard 2/3 --out " + d.str() + "/other")
                .exit_code,
            0);
  const auto other = doblab::test::run_command(doblab::test::doblab_bin() + " sweep --merge " + d.str() + "/s1 " + d.str() +
                                               "/other " + d.str() + "/s3 --out " + d.str() + "/m2");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("a shard of another sweep"), std::string::npos) << other.output;
}
