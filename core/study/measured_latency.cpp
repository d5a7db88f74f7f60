#include "core/base/regular_file.hpp"
#include "core/study/measured_latency.hpp"

#include "core/base/json_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/analysis/analyzer.hpp"
#include "core/scenario/config.hpp"
#include "core/loop/link_model.hpp"
#include "core/rundir/columns.hpp"
#include "core/rundir/csv_table.hpp"
#include "core/rundir/metrics.hpp"
#include "core/base/number_text.hpp"
#include "core/rundir/streaming_percentiles.hpp"

namespace doblab::analysis {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

// The latencies as they come, in bounded memory: count, min, the mean in long double (a constant
// delay comes back as itself) and the percentiles (exact up to StreamingPercentiles::kExact
// values, within 2^-11 relative beyond).
class LatencyStats {
 public:
  void add(double v) {
    min_ = count_ == 0 ? v : std::min(min_, v);
    sum_ += v;
    ++count_;
    p_.add(v);
  }
  MeasuredLatency finish(MeasuredLatency m) const {
    if (count_ == 0) fail(m.run_dir + ": no sample has a state->command latency (" + m.source + ")");
    m.count = count_;
    if (count_ > static_cast<std::int64_t>(StreamingPercentiles::kExact)) {
      m.source += "; percentiles from a histogram, within 0.05 % (more than 65 536 values)";
    }
    m.mean = static_cast<double>(sum_ / static_cast<long double>(count_));
    m.min = min_;
    const Percentiles p = p_.result();
    m.p50 = p.p50;
    m.p90 = p.p90;
    m.p99 = p.p99;
    m.max = p.max;
    return m;
  }

 private:
  std::int64_t count_ = 0;
  long double sum_ = 0.0L;
  double min_ = 0.0;
  StreamingPercentiles p_;
};

// realtime: timing.csv command_latency_us, −0.001 = no command; a line at a time.
void realtime_latency(const std::string& path, double ts, LatencyStats& out) {
  if (const auto why = regular_file_problem(path)) {
    fail(path + ": " + *why + " (a realtime run records its latency there; was the monitor running?)");
  }
  int col = -1;
  try {
    for_each_csv_row(path, {column::command_latency_us}, [&](const CsvHeader& h) { col = h.col(column::command_latency_us); },
                     [&](std::size_t, const std::vector<double>& f) {
                       const double us = f[static_cast<std::size_t>(col)];
                       if (us >= 0.0) out.add(us * 1e-6 / ts);
                     });
  } catch (const RunDirError& e) {
    fail(e.what());
  }
}

// lockstep: the delays of the run's link models, state k by state k (PlantLoop::fate order).
void lockstep_latency(const Scenario& s, std::int64_t samples, LatencyStats& out) {
  LinkModel state = LinkModel::of(s, FaultPath::state);
  LinkModel command = LinkModel::of(s, FaultPath::command);
  for (std::int64_t k = 0; k < samples; ++k) {
    const LinkDecision a = state.next(k);
    const LinkDecision b = command.next(k);
    if (!a.lost && !b.lost) out.add(a.delay_samples + b.delay_samples);
  }
}

}  // namespace

MeasuredLatency measured_latency(const std::string& run_dir) {
  namespace fs = std::filesystem;
  MeasuredLatency m;
  m.run_dir = run_dir;
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) fail(run_dir + ": not a directory (expected the directory of a doblab run)");
  const std::string summary_path = run_dir + "/summary.json";
  const JsonFile f = read_json_object_file(summary_path);  // bounded in size and depth
  if (f.error) fail(summary_path + ": " + *f.error + " (not the summary of a doblab run or simulate)");
  const nlohmann::json& summary = f.value;
  const std::string command = json_field(summary, "command", std::string(), summary_path);
  if (command != "run" && command != "simulate") fail(summary_path + ": not the summary of a doblab run or simulate");
  m.mode = command == "simulate" ? "lockstep" : json_field(summary, "mode", std::string(), summary_path);
  const std::int64_t samples = json_field(summary, "samples", std::int64_t{0}, summary_path);
  if (m.mode == "realtime") {
    const auto& sc = summary.contains("scenario") ? summary["scenario"] : nlohmann::json();
    if (!sc.is_object() || !sc.contains("sample_time") || !sc["sample_time"].is_number() ||
        !(sc["sample_time"].get<double>() > 0.0))
      fail(summary_path + ": no scenario.sample_time");
    m.run_sample_time = sc["sample_time"].get<double>();
    m.source = "timing.csv command_latency_us (realtime: state stamp -> command effective at the plant, wall clock)";
    LatencyStats st;
    realtime_latency(run_dir + "/timing.csv", m.run_sample_time, st);
    return st.finish(m);
  }
  if (m.mode != "lockstep") fail(summary_path + ": unknown mode '" + m.mode + "'");
  const std::string resolved = run_dir + "/scenario.resolved.yaml";
  if (!fs::exists(resolved, ec)) fail(resolved + ": missing (the run's scenario is needed to replay its link model)");
  Scenario s;
  try {
    s = load_scenario(resolved);
  } catch (const ConfigError& e) {
    fail(std::string(e.what()));
  }
  if (samples < 0 || samples > s.samples()) {  // before anything is allocated for them
    fail(summary_path + ": samples: expected 0.." + std::to_string(s.samples()) + " (the run's scenario), got " +
         std::to_string(samples));
  }
  m.run_sample_time = s.sample_time;
  m.source = std::string(command == "simulate" ? "simulate" : "lockstep run") +
             ": simulated-time delays of its seeded link model (state + command path), replayed from "
             "scenario.resolved.yaml over its " + std::to_string(samples) + " samples";
  LatencyStats st;
  lockstep_latency(s, samples, st);
  return st.finish(m);
}

double in_samples_of(const MeasuredLatency& m, double latency_samples, double sample_time) {
  return m.run_sample_time == sample_time ? latency_samples : latency_samples * m.run_sample_time / sample_time;
}

Scenario with_loop_delay(Scenario s, double delay_samples) {
  const double whole = std::floor(delay_samples);
  s.network.state_delay = DelayParams{};
  s.network.command_delay = DelayParams{};
  s.network.command_delay.samples = static_cast<int>(std::clamp(whole, 0.0, 1e6));
  s.network.command_delay.fraction = delay_samples - whole;
  return s;
}

nlohmann::json predict_with_delay(const Scenario& s, double delay_samples) {
  nlohmann::json j{{"loop_delay_samples", delay_samples}};
  try {
    const LoopParams p = LoopParams::from(with_loop_delay(s, delay_samples));
    check_analysis_range(p);
    const OuterLoopResult out = analyze_outer(p);
    const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["max_pole_modulus"] = out.max_pole_modulus;
    j["growth_rate_per_sample"] = finite(out.dominant.growth_rate);
    j["zeta"] = finite(out.dominant.zeta);
    j["omega_n"] = finite(out.dominant.omega_n);
    j["stable"] = out.stable;
    j["classification"] = out.stable ? "decaying" : "growing";
  } catch (const std::invalid_argument& e) {
    j["error"] = e.what();
  }
  return j;
}

nlohmann::json latency_prediction_json(const MeasuredLatency& m, const Scenario& s) {
  const double mean = in_samples_of(m, m.mean, s.sample_time);
  return nlohmann::json{
      {"run_dir", m.run_dir},
      {"mode", m.mode},
      {"source", m.source},
      {"samples_with_latency", m.count},
      {"run_sample_time", m.run_sample_time},
      {"mean_us", m.mean_us()},
      {"run_samples", {{"mean", m.mean}, {"p50", m.p50}, {"p90", m.p90}, {"p99", m.p99}, {"min", m.min}, {"max", m.max}}},
      {"loop_delay_samples", mean},
      {"replaced_delay_samples", s.network.state_delay.nominal_samples() + s.network.command_delay.nominal_samples()},
      {"distribution", "the mean is the loop delay of the prediction (an LTI model of a varying delay); p99 verdict too"},
      {"prediction", predict_with_delay(s, mean)},
      {"p99_prediction", predict_with_delay(s, in_samples_of(m, m.p99, s.sample_time))}};
}

}  // namespace doblab::analysis
