#include "core/base/regular_file.hpp"
#include "core/rundir/run_output.hpp"
#include "core/rundir/columns.hpp"
#include "core/rundir/envelope_growth.hpp"

#include "core/base/utf8.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace doblab {

TrajectoryRow trajectory_row(const SampleRecord& s) {
  TrajectoryRow row;
  row.k = s.plant.k;
  row.t = s.plant.t;
  row.q_ref = s.controller.q_ref;
  row.q = s.plant.q;
  row.qdot = s.plant.qdot;
  row.current = s.controller.current;
  row.current_applied = s.plant.current_applied;
  row.tau_dis = s.plant.tau_dis;
  row.tau_dis_hat = s.controller.tau_hat;
  row.qdd_des = s.controller.qdd_des;
  row.q_meas = s.plant.q_meas;
  row.v_meas = s.plant.v_meas;
  return row;
}

std::vector<TrajectoryRow> trajectory_rows(const SimulationResult& r) {
  std::vector<TrajectoryRow> rows;
  rows.reserve(r.samples.size());
  for (const auto& s : r.samples) rows.push_back(trajectory_row(s));
  return rows;
}

const std::array<ColumnDoc, 12> kTrajectoryColumns{{
    {column::k, "1", "sample index; t_k = k*T_s"},
    {column::t, "s", "time of sample k (simulated in lockstep, nominal in realtime)"},
    {column::q_ref, "rad", "reference position at t_k"},
    {column::q, "rad", "true position at t_k"},
    {column::qdot, "rad/s", "true velocity at t_k"},
    {column::current, "A", "I[k] computed by the controller, held on [t_k, t_k+1)"},
    {column::tau_dis, "N*m", "physical load + friction torque at t_k"},
    {column::tau_dis_hat, "N*m", "the DOb's disturbance estimate tau_hat[k]"},
    {column::current_applied, "A", "current in effect at the plant at t_k (after saturation)"},
    {column::qdd_des, "rad/s^2", "desired acceleration of the PD law"},
    {column::q_meas, "rad", "measured position sent to the controller"},
    {column::v_meas, "rad/s", "measured velocity sent to the controller"},
}};

const ColumnDoc kAxisColumn{column::axis, "1", "joint index (axes[i] of the scenario); rows by k, then axis"};

const std::array<ColumnDoc, 10> kTimingColumns{{
    {column::k, "1", "sample index"},
    {column::t, "s", "time of sample k"},
    {column::command_latency_us, "us",
     "state stamp -> command effective at the plant (incl. injected delay); -0.001: none"},
    {column::plant_period_error_us, "us", "actual - nominal start of the plant's sample (realtime)"},
    {column::controller_period_error_us, "us", "state arrival interval - T_s at the controller"},
    {column::compute_us, "us", "controller step compute time"},
    {column::deadline_miss, "0|1", "no command applied in the interval it was due for"},
    {column::watchdog, "0|1", "the watchdog holds the plant in its safe state"},
    {column::late, "0|1", "a late command was applied"},
    {column::controller_sample, "0|1", "the controller's record of this k arrived (else its values are held)"},
}};

namespace {
const std::string kHeader = csv_header(kTrajectoryColumns);
const std::string kTimingHeader = csv_header(kTimingColumns);
}  // namespace

const char* trajectory_csv_header() { return kHeader.c_str(); }

std::string trajectory_header_with_axis() {
  const std::string kt = std::string(column::k) + "," + column::t;
  return kt + "," + kAxisColumn.name + kHeader.substr(kt.size());
}
const char* timing_csv_header() { return kTimingHeader.c_str(); }

void append_timing_line(std::string& out, const TimingRow& r) {
  char line[256];
  const int n = std::snprintf(line, sizeof line, "%lld,%.9g,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,%d\n",
                              static_cast<long long>(r.k), r.t, r.command_latency_us, r.plant_period_error_us,
                              r.controller_period_error_us, r.compute_us, r.deadline_miss ? 1 : 0, r.watchdog ? 1 : 0,
                              r.late ? 1 : 0, r.has_controller ? 1 : 0);
  out.append(line, static_cast<std::size_t>(n));
}

bool parse_timing_line(const std::string& line, TimingRow& t) {
  long long k = 0;
  int miss = 0, wd = 0, late = 0, ctrl = 1, used = 0;
  const int n = std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%d,%d,%d,%d%n", &k, &t.t, &t.command_latency_us,
                            &t.plant_period_error_us, &t.controller_period_error_us, &t.compute_us, &miss, &wd, &late,
                            &ctrl, &used);
  t.k = k;
  t.deadline_miss = miss != 0;
  t.watchdog = wd != 0;
  t.late = late != 0;
  t.has_controller = ctrl != 0;
  return n == 10 && static_cast<std::size_t>(used) == line.size();
}

void append_trajectory_line(std::string& out, const TrajectoryRow& r, int precision, std::optional<std::size_t> axis) {
  char line[512];
  const int p = precision;
  int n = std::snprintf(line, sizeof line, "%lld,%.*g,", static_cast<long long>(r.k), p, r.t);
  if (axis) n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), "%zu,", *axis);
  n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), "%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g\n",
                     p, r.q_ref, p, r.q, p, r.qdot, p, r.current, p, r.tau_dis, p, r.tau_dis_hat, p, r.current_applied,
                     p, r.qdd_des, p, r.q_meas, p, r.v_meas);
  // 11 numbers of at most 24 characters, a 20-digit k and an axis always fit in 512 bytes
  out.append(line, static_cast<std::size_t>(n));
}

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::string& path, int precision, bool with_axis)
    : file_(path), precision_(precision), with_axis_(with_axis) {
  file_.write(with_axis ? trajectory_header_with_axis() : kHeader);
  file_.write("\n");
}

void TrajectoryCsvWriter::append(const TrajectoryRow& r, std::size_t axis) {
  line_.clear();
  append_trajectory_line(line_, r, precision_, with_axis_ ? std::optional(axis) : std::nullopt);
  file_.write(line_);
  ++rows_;
}

void TrajectoryCsvWriter::commit() { file_.commit(); }

void write_trajectory_csv(const std::string& path, const std::vector<TrajectoryRow>& rows, int precision) {
  TrajectoryCsvWriter w(path, precision);
  for (const auto& r : rows) w.append(r);
  w.commit();
}

namespace {
nlohmann::json columns_json(const ColumnDoc* begin, const ColumnDoc* end) {
  nlohmann::json a = nlohmann::json::array();
  for (const ColumnDoc* c = begin; c != end; ++c) a.push_back({{"name", c->name}, {"unit", c->unit}, {"description", c->description}});
  return a;
}
}  // namespace

nlohmann::json trajectory_columns_json(int precision, bool with_axis) {
  nlohmann::json columns = columns_json(kTrajectoryColumns.begin(), kTrajectoryColumns.end());
  if (with_axis) columns.insert(columns.begin() + 2, columns_json(&kAxisColumn, &kAxisColumn + 1)[0]);
  return nlohmann::json{{"file", "trajectory.csv"}, {"precision", precision}, {"columns", columns}};
}

nlohmann::json timing_columns_json() {
  return nlohmann::json{{"file", "timing.csv"}, {"columns", columns_json(kTimingColumns.begin(), kTimingColumns.end())}};
}

void write_run_trajectory(const std::string& dir, const std::vector<TrajectoryRow>& rows, const Scenario& s) {
  write_trajectory_csv(dir + "/trajectory.csv", rows, s.output_precision);
  write_json(dir + "/trajectory.columns.json", trajectory_columns_json(s.output_precision));
}

namespace {
// The line as doblab writes it, read by std::from_chars (exact, like strtod, and 5–10× faster
// than sscanf); false for anything else (a sign, a space), which the sscanf grammar then decides.
bool parse_trajectory_fast(const std::string& line, TrajectoryRow& r) {
  const char* p = line.data();
  const char* end = p + line.size();
  auto k = std::from_chars(p, end, r.k);
  if (k.ec != std::errc() || k.ptr == end || *k.ptr != ',') return false;
  p = k.ptr + 1;
  double* fields[] = {&r.t, &r.q_ref, &r.q, &r.qdot, &r.current, &r.tau_dis, &r.tau_dis_hat, &r.current_applied,
                      &r.qdd_des, &r.q_meas, &r.v_meas};
  for (std::size_t i = 0; i < std::size(fields); ++i) {
    const auto v = std::from_chars(p, end, *fields[i]);
    if (v.ec != std::errc()) return false;
    const bool last = i + 1 == std::size(fields);
    if (last ? v.ptr != end : (v.ptr == end || *v.ptr != ',')) return false;
    p = v.ptr + 1;
  }
  return true;
}
}  // namespace

bool parse_trajectory_line(const std::string& line, TrajectoryRow& r) {
  if (parse_trajectory_fast(line, r)) return true;
  long long k = 0;
  int used = -1;  // the whole line must be the 12 fields: a NUL (c_str() ends there) or trailing text is no row
  const int n = std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf%n", &k, &r.t, &r.q_ref,
                            &r.q, &r.qdot, &r.current, &r.tau_dis, &r.tau_dis_hat, &r.current_applied, &r.qdd_des,
                            &r.q_meas, &r.v_meas, &used);
  r.k = k;
  return n == 12 && static_cast<std::size_t>(used) == line.size();
}

namespace {
// k,t,axis,…: the axis taken out of `line` (the rest is a single-axis row); nullopt if malformed.
std::optional<std::size_t> take_axis(std::string& line) {
  const auto c1 = line.find(','), c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
  const auto c3 = c2 == std::string::npos ? c2 : line.find(',', c2 + 1);
  const std::string digits = c3 == std::string::npos ? "" : line.substr(c2 + 1, c3 - c2 - 1);
  if (digits.empty() || digits.size() > 3 || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  line.erase(c2, c3 - c2);
  return std::stoul(digits);
}

// The one trajectory.csv reader: either layout, or (single_only) the single-axis one alone.
void read_rows(const std::string& path, bool single_only, const std::function<void(std::size_t, const TrajectoryRow&)>& row) {
  if (const auto why = regular_file_problem(path)) throw std::runtime_error("cannot read " + path + ": " + *why);
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  const bool with_axis = line == trajectory_header_with_axis();
  if (with_axis && single_only) throw std::runtime_error(path + ": a trajectory of several axes (its axis column)");
  if (!with_axis && line != kHeader) throw std::runtime_error(path + ": unexpected header");
  while (std::getline(in, line)) {
    TrajectoryRow r;
    const std::optional<std::size_t> axis = with_axis ? take_axis(line) : std::optional<std::size_t>(0);
    if (!axis || !parse_trajectory_line(line, r)) throw std::runtime_error(path + ": malformed row: " + printable(line));
    row(*axis, r);
  }
}
}  // namespace

void for_each_trajectory_row(const std::string& path, const std::function<void(const TrajectoryRow&)>& row) {
  read_rows(path, true, [&row](std::size_t, const TrajectoryRow& r) { row(r); });
}

void for_each_axis_row(const std::string& path, const std::function<void(std::size_t, const TrajectoryRow&)>& row) {
  read_rows(path, false, row);
}

std::vector<TrajectoryRow> read_trajectory_csv(const std::string& path) {
  std::vector<TrajectoryRow> rows;
  for_each_trajectory_row(path, [&rows](const TrajectoryRow& r) { rows.push_back(r); });
  return rows;
}

static nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

namespace {

nlohmann::json finite(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json growth_json(const EnvelopeGrowth& g) {
  return {{"growth_rate_per_sample", finite(g.rate)},
          {"classification", g.classification},
          {"window_samples", g.window},
          {"fit_samples", {g.fit_first, g.fit_last}}};
}

std::optional<double> number(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? std::optional<double>(j[key].get<double>())
                                                                 : std::nullopt;
}

EnvelopeGrowth growth_from(const nlohmann::json& o) {
  EnvelopeGrowth g;
  if (!o.is_object()) return g;
  g.rate = number(o, "growth_rate_per_sample");
  if (o.contains("classification") && o["classification"].is_string()) g.classification = o["classification"];
  return g;
}

}  // namespace

nlohmann::json verdict_json(const std::string& against, const std::string& predicted, const std::string& observed) {
  return {{"against", against},
          {"predicted", predicted},
          {"observed", observed},
          {"agrees", classes_agree(observed, predicted)}};
}

nlohmann::json summary_json(const Summary& s) {
  nlohmann::json observed = growth_json(s.observed);
  observed["signal"] = s.observed_signal;
  observed["forced_by"] = s.forced_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.forced_by);
  observed["signals"] = nlohmann::json::object();
  for (const auto& sg : s.observed_signals) observed["signals"][sg.signal] = growth_json(sg.growth);
  // The verdict at the configured loop delay (a realtime run's report replaces it by the one at
  // the loop delay it measured: cli/latency_report.cpp).
  const nlohmann::json verdict = s.predicted_class.empty()
                                     ? nlohmann::json(nullptr)
                                     : verdict_json("configured loop delay", s.predicted_class, s.observed.classification);
  return nlohmann::json{{"verdict", verdict},
                        {"rms_error", s.rms_error},
                        {"max_abs_q", s.max_abs_q},
                        {"max_abs_current", s.max_abs_current},
                        {"overshoot_pct", opt(s.overshoot_pct)},
                        {"settling_time_2pct", opt(s.settling_time_2pct)},
                        {"step_window", {opt(s.step_window_start), opt(s.step_window_end)}},
                        {"step_metrics_withheld", s.step_metrics_withheld.empty() ? nlohmann::json(nullptr)
                                                                                  : nlohmann::json(s.step_metrics_withheld)},
                        {"diverged", s.diverged},
                        {"t_diverge", opt(s.t_diverge)},
                        {"samples", s.samples},
                        {"observed", observed},
                        {"predicted",
                         {{"max_pole_modulus", finite(s.predicted_max_pole_modulus)},
                          {"growth_rate_per_sample", finite(s.predicted_growth_rate)},
                          {"zeta", finite(s.predicted_zeta)},
                          {"omega_n", finite(s.predicted_omega_n)},
                          {"time_constant", finite(s.predicted_time_constant)},
                          {"classification", s.predicted_class},
                          {"outside_model", s.predicted_outside_model}}},
                        {"predicted_segments", analysis::segments_json(s.predicted_segments)}};
}

nlohmann::json robot_summary_json(const Scenario& s, const std::vector<Summary>& axes) {
  nlohmann::json list = nlohmann::json::array();
  std::size_t worst = 0;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    nlohmann::json a = summary_json(axes[i]);
    a["axis"] = i;
    list.push_back(a);
    if (class_rank(axes[i].observed.classification) > class_rank(axes[worst].observed.classification)) worst = i;
  }
  nlohmann::json j = axes.size() == 1 ? summary_json(axes[0]) : nlohmann::json::object();
  if (axes.size() > 1) {
    j["diverged"] = std::any_of(axes.begin(), axes.end(), [](const Summary& a) { return a.diverged; });
    j["t_diverge"] = list[0]["t_diverge"];
    j["samples"] = axes[0].samples;
    j["observed"] = {{"classification", axes[worst].observed.classification}, {"axis", worst},
                     {"signal", axes[worst].observed_signal}};
  }
  j["robot"] = to_string(s.robot->model);
  j["axes"] = list;
  return j;
}

Summary summary_from_json(const nlohmann::json& j) {
  Summary sum;
  if (!j.is_object()) return sum;
  sum.rms_error = number(j, "rms_error").value_or(0.0);
  sum.max_abs_q = number(j, "max_abs_q").value_or(0.0);
  sum.max_abs_current = number(j, "max_abs_current").value_or(0.0);
  sum.overshoot_pct = number(j, "overshoot_pct");
  sum.settling_time_2pct = number(j, "settling_time_2pct");
  if (j.contains("step_metrics_withheld") && j["step_metrics_withheld"].is_string())
    sum.step_metrics_withheld = j["step_metrics_withheld"];
  sum.diverged = j.contains("diverged") && j["diverged"].is_boolean() && j["diverged"].get<bool>();
  sum.t_diverge = number(j, "t_diverge");
  sum.samples = static_cast<std::int64_t>(number(j, "samples").value_or(0.0));
  const nlohmann::json none = nlohmann::json::object();
  const auto& o = j.contains("observed") && j["observed"].is_object() ? j["observed"] : none;
  sum.observed = growth_from(o);
  if (o.contains("signal") && o["signal"].is_string()) sum.observed_signal = o["signal"];
  if (o.contains("forced_by") && o["forced_by"].is_string()) sum.forced_by = o["forced_by"];
  if (o.contains("signals") && o["signals"].is_object())
    for (const char* name : {"error", "current", "tau_dis_hat"})
      if (o["signals"].contains(name)) sum.observed_signals.push_back({name, growth_from(o["signals"][name])});
  const auto& p = j.contains("predicted") && j["predicted"].is_object() ? j["predicted"] : none;
  if (number(p, "max_pole_modulus") && number(p, "growth_rate_per_sample") && number(p, "zeta") && number(p, "omega_n")) {
    sum.predicted_max_pole_modulus = number(p, "max_pole_modulus");
    sum.predicted_growth_rate = number(p, "growth_rate_per_sample");
    sum.predicted_zeta = number(p, "zeta");
    sum.predicted_omega_n = number(p, "omega_n");
    sum.predicted_time_constant = number(p, "time_constant");
    if (p.contains("classification") && p["classification"].is_string()) sum.predicted_class = p["classification"];
    if (p.contains("outside_model") && p["outside_model"].is_array())
      for (const auto& e : p["outside_model"])
        if (e.is_string()) sum.predicted_outside_model.push_back(e);
  }
  return sum;
}

nlohmann::json scenario_json(const Scenario& s) {
  const auto& p = s.plant;
  const auto& c = s.controller;
  nlohmann::json j{
      {"name", s.name},
      {"mode", to_string(s.mode)},
      {"sample_time", s.sample_time},
      {"duration", s.duration},
      {"alpha", s.alpha()},
      {"x", s.x()},
      {"inertia", p.inertia},
      {"torque_constant", p.torque_constant},
      {"nominal_inertia", c.nominal_inertia},
      {"nominal_torque_constant", c.nominal_torque_constant},
      {"dob_bandwidth", c.dob_bandwidth},
      {"dob_variant", to_string(c.dob_variant)},
      {"kp", c.kp},
      {"kd", c.kd},
      {"derivative_on", to_string(c.derivative_on)},
      {"velocity_bandwidth", p.sensor.velocity_bandwidth ? nlohmann::json(*p.sensor.velocity_bandwidth)
                                                          : nlohmann::json(nullptr)},
      {"velocity_filter", to_string(p.sensor.velocity_filter)},
      {"viscous_friction", p.disturbance.friction.viscous},
      {"state_delay_samples", s.network.state_delay.nominal_samples()},
      {"command_delay_samples", s.network.command_delay.nominal_samples()},
      {"position_delay_samples", p.sensor.position_delay.total()},
  };
  return j;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  AtomicFile f(path);
  f.write(j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace));
  f.write("\n");
  f.commit();
}

std::string human_summary(const Scenario& s, const Summary& sum) {
  char buf[1024];
  auto o = [](const std::optional<double>& v, double scale, const char* unit) {
    if (!v) return std::string("n/a");
    char b[64];
    std::snprintf(b, sizeof b, "%.4g%s", *v * scale, unit);
    return std::string(b);
  };
  std::snprintf(buf, sizeof buf,
                "%s: alpha=%.4g  g_DOb=%.6g rad/s  T_s=%.3g s  x=alpha*g*T_s=%.4g  DOb=%s\n"
                "  samples %lld   rms error %.4g rad   max |q| %.4g rad   max |I| %.4g A\n"
                "  overshoot %s   settling (2%%) %s   %s%s\n",
                s.name.c_str(), s.alpha(), s.controller.dob_bandwidth, s.sample_time, s.x(),
                to_string(s.controller.dob_variant), static_cast<long long>(sum.samples), sum.rms_error, sum.max_abs_q,
                sum.max_abs_current, o(sum.overshoot_pct, 1.0, " %").c_str(),
                o(sum.settling_time_2pct, 1.0, " s").c_str(),
                sum.diverged ? ("DIVERGED at t=" + o(sum.t_diverge, 1.0, " s")).c_str()
                             : (sum.observed.classification == "unknown" ? "class unknown (too short to fit)"
                                                                         : sum.observed.classification.c_str()),
                sum.step_metrics_withheld.empty() ? "" : ("  (" + sum.step_metrics_withheld + ")").c_str());
  std::string text = buf;
  // Observed envelope growth of every signal next to the prediction (core/rundir/metrics.hpp).
  std::snprintf(buf, sizeof buf, "  observed: %s%s, growth %s/sample", sum.observed.classification.c_str(),
                sum.observed_signal.empty() ? "" : (" (in " + sum.observed_signal + ")").c_str(),
                o(sum.observed.rate, 1.0, "").c_str());
  text += buf;
  std::string each;
  for (const auto& sg : sum.observed_signals)
    each += (each.empty() ? "" : ", ") + sg.signal + " " + sg.growth.classification + " " + o(sg.growth.rate, 1.0, "");
  if (!each.empty()) text += " [" + each + "]";
  if (!sum.predicted_class.empty()) {
    std::snprintf(buf, sizeof buf,
                  "   predicted: %s (%s), ln max|p| = %.4g/sample (max|p| = %.10g), zeta = %.3g, omega_n = %.4g "
                  "rad/s, tau = %s",
                  sum.predicted_class == "decaying" ? "stable" : "UNSTABLE", sum.predicted_class.c_str(), *sum.predicted_growth_rate, *sum.predicted_max_pole_modulus,
                  *sum.predicted_zeta, *sum.predicted_omega_n, o(sum.predicted_time_constant, 1.0, " s").c_str());
    text += buf;
    std::string outside;
    for (const auto& e : sum.predicted_outside_model) outside += (outside.empty() ? "" : "; ") + e;
    if (!outside.empty()) text += "\n  outside the linear model: " + outside;
  }
  if (!sum.forced_by.empty()) text += "\n  (forced by " + sum.forced_by + " for the whole run: the envelopes include the forced response)";
  // Per segment of the fault timeline (analysis/segments.hpp), when it has linear faults.
  if (analysis::has_linear_faults(s.faults)) {
    text += "\n  " + analysis::prediction_line(sum.predicted_segments.empty() ? analysis::predict_segments(s) : sum.predicted_segments);
  }
  if (sum.max_abs_current > kPlausibleCurrent) {  // a note, not an error: the run is what was asked for
    std::snprintf(buf, sizeof buf,
                  "\n  note: max |I| = %.4g A is above 1 kA, beyond what servo amplifiers deliver (%s)", sum.max_abs_current,
                  s.plant.current_limit ? "check the units" : "no plant.current_limit; or check the units");
    text += buf;
  }
  return text + "\n";
}

}  // namespace doblab
