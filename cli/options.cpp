#include "cli/options.hpp"

#include "core/base/number_text.hpp"

#include <algorithm>
#include <cmath>

namespace doblab::cli {

ScenarioArgs parse_scenario_args(const std::vector<std::string>& args, const std::vector<std::string>& value_flags,
                                 const std::vector<std::string>& bool_flags) {
  ScenarioArgs a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&](const std::string& flag) {
      if (i + 1 >= args.size()) throw UsageError(flag + " needs a value");
      return args[++i];
    };
    if (s == "-h" || s == "--help") {
      a.help = true;
    } else if (s == "--out") {
      a.out = value(s);
      if (a.out->empty()) throw UsageError("--out: expected a directory, got an empty path");
    } else if (s == "--force") {
      a.force = true;
    } else if (s == "--set") {
      a.overrides.push_back(value(s));
    } else if (s.rfind("--set=", 0) == 0) {
      a.overrides.push_back(s.substr(6));
    } else if (std::find(value_flags.begin(), value_flags.end(), s) != value_flags.end()) {
      a.rest.push_back(s);
      a.rest.push_back(value(s));
    } else if (std::find(bool_flags.begin(), bool_flags.end(), s) != bool_flags.end()) {
      a.rest.push_back(s);
    } else if (s.rfind("-", 0) == 0) {
      throw UsageError("unknown option '" + s + "'");
    } else if (a.config.empty()) {
      a.config = s;
    } else {
      throw UsageError("unexpected argument '" + s + "' (one CONFIG file expected)");
    }
  }
  if (!a.help && a.config.empty()) throw UsageError("missing CONFIG (a scenario YAML file)");
  return a;
}

std::optional<std::string> flag_value(const std::vector<std::string>& rest, const std::string& flag) {
  std::optional<std::string> v;
  for (std::size_t i = 0; i + 1 < rest.size(); ++i) {
    if (rest[i] == flag) v = rest[i + 1];
  }
  return v;
}

bool has_flag(const std::vector<std::string>& rest, const std::string& flag) {
  return std::find(rest.begin(), rest.end(), flag) != rest.end();
}

std::size_t joint_option(const std::string& flag, const std::string& text) {
  const auto v = parse_finite_number(text);
  if (!v || *v < 0 || *v > 63 || *v != static_cast<double>(static_cast<int>(*v))) {
    throw UsageError(flag + ": expected a joint index 0..63, got '" + text + "'");
  }
  return static_cast<std::size_t>(*v);
}

double parse_double(const std::string& flag, const std::string& text) {
  const auto v = parse_finite_number(text);
  if (!v) throw UsageError(flag + ": expected a number, got '" + text + "'");
  return *v;
}

std::int64_t parse_integer(const std::string& flag, const std::string& text, std::int64_t lo, std::int64_t hi) {
  const double v = parse_double(flag, text);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    throw UsageError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
                     text + "'");
  }
  return static_cast<std::int64_t>(v);
}

}  // namespace doblab::cli
