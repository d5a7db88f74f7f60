#include "dashboard/replay.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dashboard/prediction.hpp"

namespace doblab::dashboard {

using nlohmann::json;

json scenario_meta(const Scenario& s) {
  return {{"name", s.name},
          {"mode", to_string(s.mode)},
          {"sample_time", s.sample_time},
          {"duration", s.duration},
          {"alpha", s.alpha()},
          {"g_dob", s.controller.dob_bandwidth},
          {"x", s.x()},
          {"dob_variant", to_string(s.controller.dob_variant)},
          {"kp", s.controller.kp},
          {"kd", s.controller.kd},
          {"state_delay_samples", s.network.state_delay.nominal_samples()},
          {"command_delay_samples", s.network.command_delay.nominal_samples()}};
}

// The arm's poses at up to `frames` + 1 instants, every n-th sample and the last (a drawing of
// the configuration, not a signal: the position panels keep every spike); a pose joint 1 lacks
// is null.
json arm_json(const ArmPoses& a, std::size_t frames) {
  const std::size_t n = a.t.size(), stride = std::max<std::size_t>(1, (n + frames - 1) / std::max<std::size_t>(1, frames));
  json t = json::array(), q1 = json::array(), q2 = json::array();
  const auto add = [&](std::size_t i) {
    t.push_back(a.t[i]);
    q1.push_back(a.q1[i]);
    q2.push_back(std::isfinite(a.q2[i]) ? json(a.q2[i]) : json(nullptr));
  };
  for (std::size_t i = 0; i < n; i += stride) add(i);
  if (n > 0 && (n - 1) % stride != 0) add(n - 1);  // the last pose too
  return {{"links", {a.l1, a.l2}}, {"t", t}, {"q1", q1}, {"q2", q2}, {"every", stride},
          {"note", "poses every " + std::to_string(stride) + " samples (a drawing of the configuration)"}};
}

json replay_payload(const RunDirectory& r, std::size_t max_points, const std::optional<Scenario>& scenario) {
  std::optional<Scenario> full = scenario ? scenario : r.scenario;
  std::optional<Scenario> loop = full ? full : scenario_from_summary(r.summary);

  json meta = loop ? scenario_meta(*loop) : json::object();
  const json& sum = r.summary;
  if (sum.contains("scenario") && sum["scenario"].is_object()) {
    for (const char* key : {"name", "mode"}) {
      if (sum["scenario"].contains(key)) meta[key] = sum["scenario"][key];
    }
  }
  if (!meta.contains("name")) meta["name"] = std::filesystem::path(r.dir).filename().string();
  for (const char* key : {"run_id", "command", "version", "complete", "hosts", "mode"}) {
    if (sum.contains(key)) meta[key] = sum[key];
    if (r.run.contains(key) && !r.run[key].is_null()) meta[key] = r.run[key];
  }
  meta["dir"] = r.dir;
  if (r.joint) {  // one joint of a run of several axes (docs/design.md §12)
    meta["joint"] = *r.joint;
    meta["name"] = meta["name"].get<std::string>() + " joint " + std::to_string(*r.joint);
  }
  meta["samples"] = r.points.size();
  meta["has_timing"] = r.has_timing;
  meta["summary"] = sum;

  json stats = latency_stats(r).json();
  stats["deadline_misses"] = r.points.empty() ? 0 : r.points.back().misses;
  stats["late"] = r.points.empty() ? 0 : r.points.back().late;
  stats["lost"] = r.points.empty() ? 0 : r.points.back().lost;
  stats["samples"] = r.points.size();
  json counters = json::object();
  for (const char* node : {"plant", "controller"}) {
    if (sum.contains(node) && sum[node].is_object()) counters[node] = sum[node];
  }
  stats["counters"] = counters;

  json prediction;
  try {
    if (loop) {
      prediction = predicted_verdict(*loop);
      if (full) {
        prediction["response"] = predicted_response(*full, 4000);
      } else {
        prediction["response_note"] =
            (r.scenario_error.empty() ? std::string("no scenario.resolved.yaml in the run directory")
                                      : "scenario.resolved.yaml did not load (" + r.scenario_error + ")") +
            " and no --config: the loop parameters come from summary.json, the reference and load are unknown, "
            "so the linear response is not drawn";
      }
    } else {
      prediction = json{{"error", "no scenario: neither scenario.resolved.yaml nor a scenario block in summary.json"}};
    }
  } catch (const std::exception& e) {
    prediction = json{{"error", std::string("analysis failed: ") + e.what()}};
  }

  json out{{"meta", meta},
          {"series", series_json(decimate_m4(r.points, max_points))},
          {"events", r.events},
          {"stats", stats},
          {"prediction", prediction}};
  if (r.arm) out["arm"] = arm_json(*r.arm, kArmFrames);
  return out;
}

}  // namespace doblab::dashboard
