// Levenshtein distance and the "did you mean" candidate.
#include <gtest/gtest.h>

#include "core/base/edit_distance.hpp"

using namespace doblab;

TEST(EditDistance, Levenshtein) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "ab"), 2u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("inertai", "inertia"), 2u);  // a transposition costs two
  EXPECT_EQ(edit_distance("bandwith", "bandwidth"), 1u);
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
}

TEST(EditDistance, ClosestMatchOnlyForLikelyTypos) {
  const std::vector<std::string> keys{"inertia", "torque_constant", "current_limit", "substeps"};
  EXPECT_EQ(closest_match("inertai", keys), "inertia");
  EXPECT_EQ(closest_match("torque_constnt", keys), "torque_constant");
  EXPECT_EQ(closest_match("substep", keys), "substeps");
  EXPECT_FALSE(closest_match("x", keys).has_value());
  EXPECT_FALSE(closest_match("velocity", keys).has_value());
  EXPECT_FALSE(closest_match(std::string(500, 'a'), keys).has_value());
  EXPECT_EQ(closest_match("ab", {"ac", "ab"}), "ab");  // exact wins over a distance-1 candidate
}
