#include "dashboard/replay.hpp"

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

  return {{"meta", meta},
          {"series", series_json(decimate_m4(r.points, max_points))},
          {"events", r.events},
          {"stats", stats},
          {"prediction", prediction}};
}

}  // namespace doblab::dashboard
