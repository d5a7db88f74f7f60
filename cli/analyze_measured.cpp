#include "cli/analyze_measured.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <stdexcept>

#include "cli/python_script.hpp"
#include "core/study/measured_sensitivity.hpp"
#include "core/base/atomic_file.hpp"
#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"
#include "core/rundir/run_output.hpp"
#include "core/scenario/session.hpp"

namespace doblab::cli {

namespace {

using analysis::Complex;

double hz(double theta, double ts) { return theta / (2.0 * std::numbers::pi * ts); }
double pct(Complex measured, Complex predicted) {
  return 100.0 * (std::abs(measured) - std::abs(predicted)) / std::abs(predicted);
}

nlohmann::json complex_json(Complex c) { return nlohmann::json::array({c.real(), c.imag()}); }

nlohmann::json to_json(const analysis::MeasuredSensitivity& m, double ts) {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : m.points) {
    pts.push_back({{"harmonic", p.harmonic},
                   {"frequency_hz", p.frequency_hz},
                   {"theta", p.theta},
                   {"load_amplitude", p.load_amplitude},
                   {"S_i", {{"measured", std::abs(p.s_i)}, {"predicted", std::abs(p.s_i_pred)}}},
                   {"T_i", {{"measured", std::abs(p.t_i)}, {"predicted", std::abs(p.t_i_pred)}}},
                   {"S_o", {{"measured", std::abs(p.s_o)}, {"predicted", std::abs(p.s_o_pred)}}},
                   {"S_input", {{"measured", std::abs(p.s_in)}, {"predicted", std::abs(p.s_in_pred)}}},
                   {"S_i_complex", {{"measured", complex_json(p.s_i)}, {"predicted", complex_json(p.s_i_pred)}}}});
  }
  auto peak = [&](const analysis::Peak& pred, const analysis::MeasuredPeak& meas) {
    return nlohmann::json{{"predicted", pred.value},
                          {"predicted_hz", hz(pred.theta, ts)},
                          {"measured", meas.value},
                          {"measured_hz", hz(meas.theta, ts)}};
  };
  return {{"window", {{"first_sample", m.first_sample}, {"periods", m.periods}, {"period_samples", m.period_samples},
                      {"settle_samples", m.settle_samples}, {"settle_max_pole_modulus", m.settle_modulus}}},
          {"exact", m.exact},
          {"exact_tolerance", analysis::kExactTolerance},
          {"errors", {{"S_i", m.errors.s_i}, {"T_i", m.errors.t_i}, {"S_o", m.errors.s_o}, {"S_input", m.errors.s_in}}},
          {"notes", m.notes},
          {"peaks",
           {{"S_i", peak(m.s_i_peak_pred, m.s_i_peak)},
            {"T_i", peak(m.t_i_peak_pred, m.t_i_peak)},
            {"S_o", peak(m.s_o_peak_pred, m.s_o_peak)},
            {"S_input", peak(m.s_in_peak_pred, m.s_in_peak)}}},
          {"points", pts}};
}

std::string report(const analysis::MeasuredSensitivity& m, const Scenario& run, const std::string& run_dir) {
  const double ts = run.sample_time;
  std::string t;
  char line[400];
  std::snprintf(line, sizeof line,
                "measured sensitivity of %s (multisine %zu tones, period %lld samples)\n"
                "window: samples %lld..%lld (%lld periods), settled %lld samples after the start (max|p| %.6g)\n"
                "exact for this run: %s\n\n",
                run_dir.c_str(), run.plant.disturbance.multisine.harmonics.size(),
                static_cast<long long>(m.period_samples), static_cast<long long>(m.first_sample),
                static_cast<long long>(m.first_sample + m.periods * m.period_samples - 1),
                static_cast<long long>(m.periods), static_cast<long long>(m.settle_samples), m.settle_modulus,
                m.exact ? "yes (linear loop, whole periods in steady state, every tone within 1e-6 of the prediction)"
                        : "no (see notes)");
  t += line;
  std::snprintf(line, sizeof line, "%12s %8s | %10s %10s %8s | %10s %10s | %10s %10s | %10s %10s\n", "f (Hz)",
                "wT_s", "|S_i| pred", "measured", "err %", "|T_i| pred", "measured", "|S_o| pred", "measured",
                "|S_in| pred", "measured");
  t += line;
  for (const auto& p : m.points) {
    std::snprintf(line, sizeof line, "%12.6g %8.5f | %10.6g %10.6g %+8.4f | %10.6g %10.6g | %10.6g %10.6g | %10.6g %10.6g\n",
                  p.frequency_hz, p.theta, std::abs(p.s_i_pred), std::abs(p.s_i), pct(p.s_i, p.s_i_pred),
                  std::abs(p.t_i_pred), std::abs(p.t_i), std::abs(p.s_o_pred), std::abs(p.s_o), std::abs(p.s_in_pred),
                  std::abs(p.s_in));
    t += line;
  }
  std::snprintf(line, sizeof line,
                "\nlargest |measured - predicted|/|predicted| over the tones (complex): S_i %.3g, T_i %.3g, S_o %.3g, "
                "S_in %.3g (exact needs <= %.0e)\n",
                m.errors.s_i, m.errors.t_i, m.errors.s_o, m.errors.s_in, analysis::kExactTolerance);
  t += line;
  auto peak_line = [&](const char* name, const analysis::Peak& pred, const analysis::MeasuredPeak& meas) {
    std::snprintf(line, sizeof line, "  %-6s predicted peak %.6g at %.6g Hz (wT_s %.4f); largest measured %.6g at %.6g Hz\n",
                  name, pred.value, hz(pred.theta, ts), pred.theta, meas.value, hz(meas.theta, ts));
    t += line;
  };
  t += "\npeaks (waterbed, Eq. 8: the area of ln|S_i| below 0 returns above it before Nyquist):\n";
  peak_line("S_i", m.s_i_peak_pred, m.s_i_peak);
  peak_line("T_i", m.t_i_peak_pred, m.t_i_peak);
  peak_line("S_o", m.s_o_peak_pred, m.s_o_peak);
  peak_line("S_in", m.s_in_peak_pred, m.s_in_peak);
  for (const auto& n : m.notes) t += "note: " + n + "\n";
  return t;
}

void write_csvs(const analysis::MeasuredSensitivity& m, const Scenario& predict, const std::string& dir) {
  {
    AtomicFile f(dir + "/measured_sensitivity.csv");
    f.write("harmonic,frequency_hz,theta,load_amplitude,S_i_pred,S_i_meas,T_i_pred,T_i_meas,S_o_pred,S_o_meas,"
            "S_in_pred,S_in_meas\n");
    char line[512];
    for (const auto& p : m.points) {
      std::snprintf(line, sizeof line, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    p.harmonic, p.frequency_hz, p.theta, p.load_amplitude, std::abs(p.s_i_pred), std::abs(p.s_i),
                    std::abs(p.t_i_pred), std::abs(p.t_i), std::abs(p.s_o_pred), std::abs(p.s_o), std::abs(p.s_in_pred),
                    std::abs(p.s_in));
      f.write(line);
    }
    f.commit();
  }
  // The predicted curves on a dense grid, for the plot.
  const analysis::LoopParams p = analysis::LoopParams::from(predict);
  const auto inner = analysis::loop_gain(p, analysis::LoopBreak::inner_open, analysis::plant_model(p, false));
  const auto position = analysis::loop_gain(p, analysis::LoopBreak::position, analysis::plant_model(p, true));
  const auto input = analysis::loop_gain(p, analysis::LoopBreak::plant_input, analysis::plant_model(p, true));
  AtomicFile f(dir + "/predicted_sensitivity.csv");
  f.write("theta,frequency_hz,S_i,T_i,S_o,S_in\n");
  char line[256];
  for (double th : analysis::frequency_grid(1e-4, 400, 400)) {
    const Complex li = inner(th);
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", th, hz(th, predict.sample_time),
                  std::abs(1.0 / (1.0 + li)), std::abs(li / (1.0 + li)), std::abs(1.0 / (1.0 + position(th))),
                  std::abs(1.0 / (1.0 + input(th))));
    f.write(line);
  }
  f.commit();
}

void plot(const std::string& dir) {
  const std::string script = doblab::data_file("scripts/plot_measured.py");
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::cerr << "doblab analyze: warning: " << (std::filesystem::exists(python) ? script : python)
              << " not found; plot not rendered (CSV data written)\n";
    return;
  }
  // An argv, never a shell line; the absolute path keeps a leading '-' from reading as an option.
  const auto r = run_python_script(python, script, {std::filesystem::absolute(dir).string()});
  if (!r.ok()) {
    std::cerr << "doblab analyze: warning: plotting failed (" << script_failure(python, r) << "); CSV data written\n";
  }
}

}  // namespace

int analyze_measured(const Scenario& config, const std::string& run_dir, bool json,
                     const std::optional<std::string>& export_dir, std::optional<double> settle_seconds) {
  const std::string resolved = run_dir + "/scenario.resolved.yaml";
  const std::string trajectory = run_dir + "/trajectory.csv";
  if (!std::filesystem::is_regular_file(trajectory)) {
    throw ConfigError(trajectory + ": not found (--measured needs a run directory of doblab simulate or run)");
  }
  // The run is inverted with the scenario it was made with; the prediction is CONFIG's.
  const Scenario run = std::filesystem::is_regular_file(resolved) ? load_scenario(resolved) : config;
  if (const auto d = runtime::first_difference(runtime::canonical_text(config), runtime::canonical_text(run))) {
    std::cerr << "doblab analyze: note: the run was made with a different scenario (" << d->key << ": " << d->theirs
              << " in the run, " << d->ours << " in " << config.source_file << "); the prediction is CONFIG's\n";
  }
  analysis::RunSignals sig;
  std::vector<TrajectoryRow> rows;
  try {
    rows = read_trajectory_csv(trajectory);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {  // the inversion needs every sample, in order
    if (rows[i].k != static_cast<std::int64_t>(i)) {
      throw ConfigError(trajectory + ": row " + std::to_string(i + 1) + " has k " + std::to_string(rows[i].k) + ", expected " +
                        std::to_string(i) + " (a gap or a row out of order; --measured needs every sample k = 0, 1, 2, ...)");
    }
  }
  for (const auto& r : rows) {
    sig.q.push_back(r.q);
    sig.tau_dis.push_back(r.tau_dis);
    sig.qdot.push_back(r.qdot);
    sig.current.push_back(r.current);
    sig.qdd_des.push_back(r.qdd_des);
  }
  std::optional<std::int64_t> settle;
  if (settle_seconds) settle = static_cast<std::int64_t>(std::ceil(*settle_seconds / run.sample_time - 1e-9));
  analysis::MeasuredSensitivity m;
  try {
    m = analysis::measure_sensitivity(run, config, sig, settle);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(run_dir + ": " + e.what());
  }
  const std::string dir = export_dir ? *export_dir : run_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  write_csvs(m, config, dir);
  if (json) {
    std::cout << to_json(m, run.sample_time).dump(2) << "\n";
  } else {
    std::cout << report(m, run, run_dir);
  }
  std::cerr << "doblab analyze: wrote " << dir << "/measured_sensitivity.csv and predicted_sensitivity.csv\n";
  if (export_dir) plot(dir);
  return 0;
}

}  // namespace doblab::cli
