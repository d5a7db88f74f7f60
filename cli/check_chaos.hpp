// doblab check --chaos N [--seed S] [SCENARIO]: the lockstep property over random valid fault
// timelines (core/scenario/chaos_timeline.hpp). Per timeline: `doblab simulate` in this process and
// `doblab run` as a child (an argv), then the two directories compared: trajectory.csv byte for
// byte, the plant's fault and watchdog events (k, kind, fault), the exit codes, and the run's
// `deterministic: true`. Writes DIR/chaos.json and, per timeline, DIR/chaos-S-I/{simulate,run}.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace doblab::cli {

struct ChaosArgs {
  std::optional<std::string> base;  // default: the built-in base (written to DIR/chaos-base.yaml)
  std::uint64_t count = 0;
  std::uint64_t seed = 1;
  std::string out;
  std::vector<std::string> overrides;  // the user's --set, applied to both sides
  double timeout = 300.0;              // per run
};

// 0 when every run equals its simulation, 1 otherwise; bad input throws (exit 2).
int check_chaos(const ChaosArgs& a);

}  // namespace doblab::cli
