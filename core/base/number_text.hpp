// Numbers written as text (command-line values and YAML scalars) in one strict grammar:
//   [+-] (digits [. digits] | . digits) [(e|E) [+-] digits]
// Anything else is rejected, with a reason where a plausible reading exists:
//   hexadecimal 0x14, octal 0o17, binary 0b1, and a leading zero (017: YAML 1.1 reads it as
//   octal 15, YAML 1.2 as 17) are refused rather than guessed; "1_000", " 1", "1.5s", "nan",
//   "inf", ".inf" and values beyond the double range (1e400) are not numbers.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace doblab {

struct NumberText {
  std::optional<double> value;  // set when the text is a finite decimal number
  bool is_integer = false;      // [+-]digits only
  std::string note;             // why a number-like text was refused ("" if no better reason)
};

inline NumberText read_number_text(std::string_view text) {
  NumberText r;
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto digit = [&](std::size_t k) { return k < n && text[k] >= '0' && text[k] <= '9'; };
  if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
  const std::size_t int_start = i;
  if (i + 1 < n && text[i] == '0') {
    const char p = text[i + 1];
    if (p == 'x' || p == 'X') r.note = "hexadecimal is not accepted: write numbers in decimal";
    if (p == 'o' || p == 'O') r.note = "octal is not accepted: write numbers in decimal";
    if (p == 'b' || p == 'B') r.note = "binary is not accepted: write numbers in decimal";
    if (!r.note.empty()) return r;
  }
  while (digit(i)) ++i;
  const std::size_t int_digits = i - int_start;
  std::size_t frac_digits = 0;
  bool plain_integer = true;
  if (i < n && text[i] == '.') {
    plain_integer = false;
    ++i;
    while (digit(i)) ++i, ++frac_digits;
  }
  if (int_digits + frac_digits == 0) {
    if (text.find('_') != std::string_view::npos) r.note = "digit separators '_' are not accepted";
    return r;
  }
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    plain_integer = false;
    ++i;
    if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
    if (!digit(i)) return r;
    while (digit(i)) ++i;
  }
  if (i != n) {
    if (text.find('_') != std::string_view::npos) r.note = "digit separators '_' are not accepted";
    return r;
  }
  if (int_digits > 1 && text[int_start] == '0') {
    r.note = "a leading zero is not accepted (YAML 1.1 reads 017 as octal): write 17 or 0.17";
    return r;
  }
  // from_chars takes no leading '+'; it is locale independent and exact (round to nearest).
  const std::size_t from = (text[0] == '+') ? 1 : 0;
  double v = 0.0;
  const auto res = std::from_chars(text.data() + from, text.data() + n, v);
  if (res.ec != std::errc() || res.ptr != text.data() + n || !std::isfinite(v)) {
    r.note = "beyond the range of a double";
    return r;
  }
  r.value = v;
  r.is_integer = plain_integer;
  return r;
}

// A command-line number: the whole text must be a finite decimal number ("1e-3", "-2.5").
inline std::optional<double> parse_finite_number(const std::string& text) { return read_number_text(text).value; }

// A whole decimal integer without exponent or point ("42", "-3"), within int64.
inline std::optional<std::int64_t> parse_integer_text(std::string_view text) {
  const NumberText r = read_number_text(text);
  if (!r.value || !r.is_integer) return std::nullopt;
  const std::size_t from = (text[0] == '+') ? 1 : 0;
  std::int64_t v = 0;
  const auto res = std::from_chars(text.data() + from, text.data() + text.size(), v);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

// The inverse for reports: v with `precision` significant digits, as printf's %g writes it
// (std::ostream's default); a non-finite v is "inf", "-inf" or "nan" (no "-nan").
inline std::string write_number_text(double v, int precision = 6) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", precision < 1 ? 1 : (precision > 17 ? 17 : precision), v);
  return std::string(buf, static_cast<std::size_t>(n));
}

}  // namespace doblab
