// The Markdown report `doblab bench` prints, made from its result JSON alone (so a saved
// --out file gives the same table): the machine and the plant's scheduling, the headline table
// (figure | doblab | bare Fast DDS baseline | ratio | target | met), the realtime detail per rate
// (latency and wake-up percentiles next to the baseline's), the lockstep round trips, the
// in-process figures and the errors. "n/a" where a figure is missing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace doblab::bench {

std::string markdown_table(const nlohmann::json& result);

}  // namespace doblab::bench
