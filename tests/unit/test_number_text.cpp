#include <gtest/gtest.h>

#include "core/number_text.hpp"

using doblab::parse_finite_number;

TEST(NumberText, AcceptsWholeFiniteNumbers) {
  EXPECT_EQ(parse_finite_number("1e-3"), 1e-3);
  EXPECT_EQ(parse_finite_number("-2.5"), -2.5);
  EXPECT_EQ(parse_finite_number("15"), 15.0);
}

TEST(NumberText, RejectsEverythingElse) {
  for (const char* bad : {"", " ", "1.5s", "abc", "nan", "inf", "-inf", "0x10", "1e400", "1,5"}) {
    EXPECT_FALSE(parse_finite_number(bad).has_value()) << "'" << bad << "'";
  }
}
