// Small command-line helpers shared by the doblab subcommands.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/usage_error.hpp"

namespace doblab::cli {

using doblab::UsageError;

// CONFIG [--out DIR] [--set key=value]... as used by simulate, run and analyze; other flags are
// left in `rest` for the command to interpret.
struct ScenarioArgs {
  std::string config;
  std::optional<std::string> out;
  std::vector<std::string> overrides;
  std::vector<std::string> rest;
  bool help = false;
  bool force = false;  // --force: a --out that holds a finished run is cleared first (run_identity.hpp)
};

ScenarioArgs parse_scenario_args(const std::vector<std::string>& args, const std::vector<std::string>& value_flags = {},
                                 const std::vector<std::string>& bool_flags = {});
// Value of `--flag` in rest, if any.
std::optional<std::string> flag_value(const std::vector<std::string>& rest, const std::string& flag);
bool has_flag(const std::vector<std::string>& rest, const std::string& flag);
// --axis I, --joint I: a joint index 0..63.
std::size_t joint_option(const std::string& flag, const std::string& text);
double parse_double(const std::string& flag, const std::string& text);
// A whole number in [lo, hi] (`--flag: expected an integer in [lo, hi], got 'text'` otherwise).
std::int64_t parse_integer(const std::string& flag, const std::string& text, std::int64_t lo, std::int64_t hi);

}  // namespace doblab::cli
