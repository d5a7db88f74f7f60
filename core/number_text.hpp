// A command-line number: the whole text must be a finite decimal number ("1e-3", "-2.5");
// anything else ("", "1.5s", "nan", "inf", "0x10") is rejected.
#pragma once

#include <cmath>
#include <optional>
#include <string>

namespace doblab {

inline std::optional<double> parse_finite_number(const std::string& text) {
  if (text.empty() || text.find_first_of("xXpP") != std::string::npos) return std::nullopt;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace doblab
