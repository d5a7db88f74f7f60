#include "dashboard/run_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "core/analysis/workspace.hpp"
#include "core/rundir/run_identity.hpp"
#include <unordered_map>

#include "core/scenario/config.hpp"
#include "core/base/json_file.hpp"
#include "core/base/regular_file.hpp"
#include "core/rundir/columns.hpp"
#include "core/rundir/csv_table.hpp"

namespace doblab::dashboard {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// summary.json, run.json: one JSON object, or nullopt when the file is absent.
std::optional<json> read_json_object(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  JsonFile f = read_json_object_file(path);  // bounded in size and depth
  if (f.error) throw RunDirError(path + ": " + *f.error);
  return std::move(f.value);
}

// The sample index of data row `row` (0-based) of `path`: a whole number in [0, 2^53).
std::int64_t sample_index(double v, const std::string& path, std::size_t row) {
  if (!(v >= 0.0 && v < 9007199254740992.0) || v != std::floor(v)) {
    throw RunDirError(path + ": data row " + std::to_string(row + 1) + ": k is not a sample index (a whole number >= 0)");
  }
  return static_cast<std::int64_t>(v);
}

double field(const std::vector<double>& f, int c) { return c < 0 ? kNaN : f[static_cast<std::size_t>(c)]; }

// trajectory.csv row by row into points (k, t, q required; the others NaN when absent).
// Rows by k then axis: joint 0's row opens the pose of its k, joint 1's completes it.
void add_pose(ArmPoses& a, double axis, double t, double q) {
  if (axis == 0.0) {
    a.t.push_back(t);
    a.q1.push_back(q);
  } else if (axis == 1.0 && a.q2.size() < a.q1.size()) {
    a.q2.resize(a.q1.size() - 1, std::nan(""));  // joint 1 lost samples: no pose for them
    a.q2.push_back(q);
  }
}

void read_trajectory(const std::string& path, RunDirectory& r) {
  int ck = -1, ct = -1, cq = -1, cr = -1, ci = -1, ca = -1, cd = -1, ch = -1, cx = -1;
  const auto header = [&](const CsvHeader& h) {
    cx = h.col(column::axis);  // several axes: the picked joint's rows only
    ck = h.col(column::k), ct = h.col(column::t), cq = h.col(column::q), cr = h.col(column::q_ref);
    ci = h.col(column::current), ca = h.col(column::current_applied), cd = h.col(column::tau_dis);
    ch = h.col(column::tau_dis_hat);
    r.has_controller = cr >= 0 && ci >= 0;
  };
  for_each_csv_row(path, {column::k, column::t, column::q}, header, [&](std::size_t, const std::vector<double>& f) {
    if (r.arm && cx >= 0) add_pose(*r.arm, field(f, cx), field(f, ct), field(f, cq));
    if (cx >= 0 && field(f, cx) != static_cast<double>(r.joint.value_or(0))) return;
    SeriesPoint p;
    p.k = sample_index(field(f, ck), path, r.points.size());
    p.t = field(f, ct);
    p.q = field(f, cq);
    p.q_ref = field(f, cr);
    p.current = field(f, ci);
    p.current_applied = field(f, ca);
    p.tau_dis = field(f, cd);
    p.tau_hat = field(f, ch);
    r.points.push_back(p);
  });
  std::sort(r.points.begin(), r.points.end(), [](const auto& a, const auto& b) { return a.k < b.k; });
}

// What timing.csv says of one sample.
struct TimingOfK {
  double latency_us = kNaN;
  bool miss = false, late = false, watchdog = false;
};

// timing.csv row by row into the points' latency and cumulative counters.
void read_timing(const std::string& path, RunDirectory& r) {
  int lk = -1, ll = -1, lm = -1, lw = -1, la = -1;
  const auto header = [&](const CsvHeader& h) {
    lk = h.col(column::k), ll = h.col(column::command_latency_us), lm = h.col(column::deadline_miss);
    lw = h.col(column::watchdog), la = h.col(column::late);
  };
  std::unordered_map<std::int64_t, TimingOfK> of_k;
  std::size_t row = 0;
  for_each_csv_row(path, {column::k}, header, [&](std::size_t, const std::vector<double>& f) {
    const double lat = field(f, ll);
    of_k[sample_index(field(f, lk), path, row++)] =
        TimingOfK{(std::isfinite(lat) && lat >= 0.0) ? lat : kNaN, field(f, lm) > 0.5, field(f, la) > 0.5, field(f, lw) > 0.5};
  });
  std::int64_t misses = 0, late = 0;
  for (auto& p : r.points) {
    if (auto it = of_k.find(p.k); it != of_k.end()) {
      p.latency_us = it->second.latency_us;
      misses += it->second.miss;
      late += it->second.late;
      p.watchdog = it->second.watchdog ? 1 : 0;
    }
    p.misses = misses;
    p.late = late;
  }
  r.has_timing = true;
}

std::vector<json> read_jsonl(const std::string& path) {
  std::vector<json> out;
  for_each_jsonl_object(path, [&](std::size_t, json& j) { out.push_back(std::move(j)); });
  return out;
}

// A run of several axes is shown one joint at a time: that joint's rows, its summary.json entry
// and, for the prediction, its decoupled loop at M_ii of the initial configuration (the scenario
// then is that single axis; docs/design.md §12).
void pick_joint(RunDirectory& r, std::optional<std::size_t> axis) {
  const bool robot = r.scenario && r.scenario->robot;
  const json& listed = r.summary.contains("axes") && r.summary["axes"].is_array() ? r.summary["axes"] : json();
  const std::size_t axes = robot ? r.scenario->axes.size() : listed.is_array() ? listed.size() : 1;
  if (!axis && axes > 1) {
    throw RunDirError(r.dir + ": a run of " + std::to_string(axes) + " axes (robot:): choose the joint with --axis 0.." +
                      std::to_string(axes - 1));
  }
  const std::size_t joint = axis.value_or(0);
  if (joint >= axes) {
    throw RunDirError(r.dir + ": --axis " + std::to_string(joint) + ": the run has axes 0.." + std::to_string(axes - 1));
  }
  if (!robot && !listed.is_array()) return;  // a single-axis run
  r.joint = joint;
  if (listed.is_array() && joint < listed.size()) r.summary = json(listed[joint]);
  if (robot) r.scenario = analysis::decoupled_joint(*r.scenario, joint, analysis::joint_range(*r.scenario, joint).inertia_initial);
}

}  // namespace

RunDirectory read_run_directory(const std::string& dir, std::optional<std::size_t> axis) {
  RunDirectory r;
  r.dir = dir;
  if (!fs::is_directory(dir)) throw RunDirError(dir + ": not a directory");
  const std::string traj = dir + "/trajectory.csv";
  if (!fs::exists(traj)) throw RunDirError(dir + ": no trajectory.csv (not a doblab run directory)");

  if (auto j = read_json_object(dir + "/summary.json")) r.summary = std::move(*j);
  if (fs::exists(dir + "/scenario.resolved.yaml")) {
    try {
      r.scenario = load_scenario(dir + "/scenario.resolved.yaml");
    } catch (const ConfigError& e) {
      r.scenario_error = e.what();
    }
  }
  if (auto j = read_json_object(dir + "/run.json")) r.run = std::move(*j);
  if (const auto mixed = mixed_run_files(dir)) throw RunDirError(*mixed);
  if (r.scenario && r.scenario->robot && r.scenario->robot->model == RobotModel::planar_2r) {
    r.arm = ArmPoses{r.scenario->robot->arm.links[0].length, r.scenario->robot->arm.links[1].length, {}, {}, {}};
  }
  pick_joint(r, axis);
  read_trajectory(traj, r);
  if (r.arm) r.arm->q2.resize(r.arm->q1.size(), std::nan(""));
  if (fs::exists(dir + "/timing.csv")) read_timing(dir + "/timing.csv", r);
  // Telemetry lost: gaps in k.
  std::int64_t lost = 0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    if (i > 0) lost += std::max<std::int64_t>(0, r.points[i].k - r.points[i - 1].k - 1);
    r.points[i].lost = lost;
  }

  // Sample time: scenario, summary, or the t column.
  if (r.scenario) {
    r.sample_time = r.scenario->sample_time;
  } else if (r.summary.contains("scenario") && r.summary["scenario"].value("sample_time", 0.0) > 0.0) {
    r.sample_time = r.summary["scenario"]["sample_time"].get<double>();
  } else if (r.points.size() >= 2 && r.points[1].k != r.points[0].k) {
    r.sample_time = (r.points[1].t - r.points[0].t) / static_cast<double>(r.points[1].k - r.points[0].k);
  }

  auto t_of = [&](std::int64_t k) { return static_cast<double>(k) * r.sample_time; };
  for (auto& e : read_jsonl(dir + "/events.jsonl")) {
    json ev{{"k", e.value("k", std::int64_t{0})},
            {"source", e.value("source", std::string("?"))},
            {"kind", e.value("kind", std::string("?"))},
            {"detail", e.contains("detail") ? e["detail"] : json(nullptr)}};
    ev["t"] = t_of(ev["k"].get<std::int64_t>());
    r.events.push_back(std::move(ev));
  }
  for (auto& e : read_jsonl(dir + "/launcher.jsonl")) {
    const double t = e.value("t", 0.0);
    const auto k = r.sample_time > 0.0 ? static_cast<std::int64_t>(std::llround(t / r.sample_time)) : 0;
    json detail = e;
    detail.erase("kind");
    r.events.push_back(json{{"k", k}, {"t", t}, {"source", "launcher"}, {"kind", e.value("kind", std::string("?"))},
                            {"detail", detail}});
  }
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const json& a, const json& b) { return a["k"].get<std::int64_t>() < b["k"].get<std::int64_t>(); });
  return r;
}

LatencyStats latency_stats(const RunDirectory& r) {
  LatencyStats s;
  for (const auto& p : r.points) s.add(p.latency_us);
  return s;
}

}  // namespace doblab::dashboard
