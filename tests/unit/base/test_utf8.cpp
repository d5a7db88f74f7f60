// UTF-8 validation (RFC 3629) and the printable form of arbitrary bytes.
#include <gtest/gtest.h>

#include "core/base/utf8.hpp"

using namespace doblab;

TEST(Utf8, AcceptsWellFormedText) {
  EXPECT_TRUE(is_valid_utf8(""));
  EXPECT_TRUE(is_valid_utf8("plain ascii"));
  EXPECT_TRUE(is_valid_utf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"));  // é € 😀
  EXPECT_TRUE(is_valid_utf8("\xF4\x8F\xBF\xBF"));                            // U+10FFFF
  EXPECT_TRUE(is_valid_utf8("\xED\x9F\xBF"));                                // U+D7FF
}

TEST(Utf8, RejectsMalformedSequencesAtTheirOffset) {
  EXPECT_EQ(first_invalid_utf8("ab\xFF"), 2u);
  EXPECT_EQ(first_invalid_utf8("a\xC0\x80"), 1u);          // overlong NUL
  EXPECT_EQ(first_invalid_utf8("\xE0\x80\x80"), 0u);       // overlong 3-byte
  EXPECT_EQ(first_invalid_utf8("x\xED\xA0\x80"), 1u);      // surrogate U+D800
  EXPECT_EQ(first_invalid_utf8("\xF4\x90\x80\x80"), 0u);   // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("\xF0\x9F\x98"), 0u);       // truncated
  EXPECT_EQ(first_invalid_utf8("ok\x80"), 2u);             // lone continuation byte
  EXPECT_EQ(first_invalid_utf8("\xC3\xA9\xC3"), 2u);
}

TEST(Utf8, ControlCharacters) {
  EXPECT_EQ(first_control_char("a\tb"), 1u);
  EXPECT_EQ(first_control_char("a\tb\n", "\t\n"), std::string_view::npos);
  EXPECT_EQ(first_control_char(std::string_view("ab\0", 3)), 2u);
  EXPECT_EQ(first_control_char("a\x7F"), 1u);
  // C1 in UTF-8: CSI (U+009B) and NEL (U+0085) are controls; U+00A0 and é are text.
  EXPECT_EQ(first_control_char("ab\xC2\x9B" "31m"), 2u);
  EXPECT_EQ(first_control_char("\xC2\x85"), 0u);
  EXPECT_EQ(first_control_char("\xC2\xA0 caf\xC3\xA9 \xC3\x85"), std::string_view::npos);
}

TEST(Utf8, PrintableEscapesControlAndInvalidBytes) {
  EXPECT_EQ(printable("caf\xC3\xA9"), "caf\xC3\xA9");
  EXPECT_EQ(printable(std::string_view("a\0b\xFF\n", 5)), "a\\x00b\\xFF\\x0A");
  EXPECT_TRUE(is_valid_utf8(printable("\xED\xA0\x80\xC3")));
  EXPECT_EQ(printable("\xED\xA0\x80"), "\\xED\\xA0\\x80");
  EXPECT_EQ(printable("a\xC2\x9B" "b"), "a\\u009Bb");
}
