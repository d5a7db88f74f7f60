#include <gtest/gtest.h>

#include <limits>

#include "core/base/number_text.hpp"

using doblab::parse_finite_number;
using doblab::read_number_text;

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

TEST(NumberText, StrictDecimalGrammarWithReasons) {
  EXPECT_EQ(read_number_text("+2.5e-3").value, 2.5e-3);
  EXPECT_EQ(read_number_text(".5").value, 0.5);
  EXPECT_EQ(read_number_text("0").value, 0.0);
  EXPECT_EQ(read_number_text("0.017").value, 0.017);
  EXPECT_TRUE(read_number_text("42").is_integer);
  EXPECT_FALSE(read_number_text("42.0").is_integer);
  EXPECT_FALSE(read_number_text("4e2").is_integer);
  EXPECT_EQ(read_number_text("0x14").note, "hexadecimal is not accepted: write numbers in decimal");
  EXPECT_EQ(read_number_text("-0X1p3").note, "hexadecimal is not accepted: write numbers in decimal");
  EXPECT_EQ(read_number_text("0o17").note, "octal is not accepted: write numbers in decimal");
  EXPECT_EQ(read_number_text("0b101").note, "binary is not accepted: write numbers in decimal");
  EXPECT_EQ(read_number_text("017").note, "a leading zero is not accepted (YAML 1.1 reads 017 as octal): write 17 or 0.17");
  EXPECT_EQ(read_number_text("1_000").note, "digit separators '_' are not accepted");
  EXPECT_EQ(read_number_text("1e400").note, "beyond the range of a double");
  for (const char* bad : {" 1", "1 ", "+", "-", ".", "e5", "1e", "1e+", ".inf", "1.2.3", "--1", "+-1", "0x", "١"}) {
    EXPECT_FALSE(read_number_text(bad).value.has_value()) << "'" << bad << "'";
  }
}

TEST(NumberText, Integers) {
  EXPECT_EQ(doblab::parse_integer_text("-42"), -42);
  EXPECT_EQ(doblab::parse_integer_text("+9223372036854775807"), INT64_MAX);
  EXPECT_FALSE(doblab::parse_integer_text("9223372036854775808").has_value());
  EXPECT_FALSE(doblab::parse_integer_text("1.0").has_value());
  EXPECT_FALSE(doblab::parse_integer_text("1e3").has_value());
  EXPECT_FALSE(doblab::parse_integer_text("007").has_value());
}

TEST(NumberText, WritesSignificantDigitsAsPrintfG) {
  using doblab::write_number_text;
  EXPECT_EQ(write_number_text(1234.5678), "1234.57");
  EXPECT_EQ(write_number_text(1234.5678, 3), "1.23e+03");
  EXPECT_EQ(write_number_text(-0.000012345, 2), "-1.2e-05");
  EXPECT_EQ(write_number_text(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(write_number_text(2.0), "2");
  EXPECT_EQ(write_number_text(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(write_number_text(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(write_number_text(-std::numeric_limits<double>::quiet_NaN()), "nan");
  // What it reads back is the number it wrote, to the digits asked for.
  EXPECT_EQ(doblab::parse_finite_number(write_number_text(0.1, 17)), 0.1);
}
