#include "dashboard/prediction.hpp"

#include <cmath>
#include <complex>

#include "core/analysis/analyzer.hpp"
#include "core/runtime/simulator.hpp"
#include "dashboard/series.hpp"

namespace doblab::dashboard {

using nlohmann::json;

Scenario linear_part(const Scenario& s) {
  Scenario l = s;
  l.mode = TimingMode::lockstep;  // the discrete-time model itself (docs/design.md §2), whatever the run's timing
  l.plant.disturbance.friction = Friction{0.0, s.plant.disturbance.friction.coulomb_velocity, 0.0};
  l.plant.current_limit.reset();
  l.plant.sensor.encoder_counts.reset();
  l.plant.sensor.velocity_noise_std = 0.0;
  l.network.state_delay.jitter.reset();
  l.network.command_delay.jitter.reset();
  l.network.loss.state = 0.0;
  l.network.loss.command = 0.0;
  l.divergence_bound = 1e300;  // the linear model is drawn as it is, growing or not
  return l;
}

std::optional<Scenario> scenario_from_summary(const json& summary) {
  if (!summary.is_object() || !summary.contains("scenario") || !summary["scenario"].is_object()) return std::nullopt;
  const json& j = summary["scenario"];
  for (const char* key : {"sample_time", "inertia", "torque_constant", "nominal_inertia", "nominal_torque_constant",
                          "dob_bandwidth", "kp", "kd"}) {
    if (!j.contains(key) || !j[key].is_number()) return std::nullopt;
  }
  Scenario s;
  s.name = j.value("name", std::string("run"));
  s.mode = j.value("mode", std::string("lockstep")) == "realtime" ? TimingMode::realtime : TimingMode::lockstep;
  s.sample_time = j["sample_time"].get<double>();
  s.duration = j.value("duration", 1.0);
  s.plant.inertia = j["inertia"].get<double>();
  s.plant.torque_constant = j["torque_constant"].get<double>();
  s.controller.nominal_inertia = j["nominal_inertia"].get<double>();
  s.controller.nominal_torque_constant = j["nominal_torque_constant"].get<double>();
  s.controller.dob_bandwidth = j["dob_bandwidth"].get<double>();
  s.controller.kp = j["kp"].get<double>();
  s.controller.kd = j["kd"].get<double>();
  const std::string variant = j.value("dob_variant", std::string("paper"));
  s.controller.dob_variant = variant == "time_aligned" ? DobVariant::time_aligned
                             : variant == "off"        ? DobVariant::off
                                                       : DobVariant::paper;
  s.controller.derivative_on =
      j.value("derivative_on", std::string("error")) == "measurement" ? DerivativeOn::measurement : DerivativeOn::error;
  if (j.contains("velocity_bandwidth") && j["velocity_bandwidth"].is_number()) {
    s.plant.sensor.velocity_bandwidth = j["velocity_bandwidth"].get<double>();
  }
  s.plant.sensor.velocity_filter =
      j.value("velocity_filter", std::string("digital")) == "analog" ? VelocityFilter::analog : VelocityFilter::digital;
  auto delay = [&](const char* key, DelayParams& d) {
    const double n = j.value(key, 0.0);
    d.samples = static_cast<int>(std::floor(n));
    d.fraction = n - d.samples;
  };
  s.plant.disturbance.friction.viscous = j.value("viscous_friction", 0.0);  // in G_P (loop_model.hpp)
  delay("state_delay_samples", s.network.state_delay);
  delay("command_delay_samples", s.network.command_delay);
  return s;
}

json predicted_verdict(const Scenario& s) {
  const analysis::AnalysisResult r = analysis::analyze(s);
  json j;
  j["alpha"] = r.alpha;
  j["x"] = r.x;
  j["max_pole_modulus"] = r.outer.max_pole_modulus;
  j["stable"] = r.outer.stable;
  j["ln_max_pole"] = r.outer.max_pole_modulus > 0.0 ? std::log(r.outer.max_pole_modulus) : -1e300;
  if (!r.outer.poles.empty()) {
    const auto p = r.outer.poles.front();  // sorted by decreasing modulus
    const std::complex<double> sp = std::log(p) / s.sample_time;
    const double wn = std::abs(sp);
    j["dominant"] = {{"re", p.real()},
                     {"im", p.imag()},
                     {"modulus", std::abs(p)},
                     {"wn", wn},
                     {"zeta", wn > 0.0 ? -sp.real() / wn : 1.0}};
  }
  j["inner_pole"] = {r.inner.pole.real(), r.inner.pole.imag()};
  j["inner_stable"] = r.inner.stable;
  j["eq13"] = r.inner.eq13_holds;
  j["eq14"] = r.inner.eq14_holds;
  j["x_max"] = r.inner.x_max;
  j["S_peak"] = r.outer.s_peak.value;
  j["flags"] = r.flags;
  const bool osc = !r.outer.poles.empty() && std::abs(r.outer.poles.front().imag()) > 1e-12;
  j["verdict"] = std::string(r.outer.stable ? "stable" : "unstable") + (osc ? ", oscillatory" : "") +
                 (r.outer.stable ? " (decays)" : " (grows)");
  return j;
}

std::vector<PredictedSample> predicted_samples(const Scenario& s) {
  const SimulationResult sim = simulate(linear_part(s));
  std::vector<PredictedSample> out;
  out.reserve(sim.samples.size());
  for (const auto& rec : sim.samples) out.push_back({rec.plant.t, rec.plant.q, rec.controller.q_ref});
  return out;
}

json predicted_response(const Scenario& s, std::size_t max_points) {
  const std::vector<PredictedSample> all = predicted_samples(s);
  json t = json::array(), q = json::array(), qr = json::array();
  for (std::size_t i : pick_evenly(all.size(), max_points)) {
    t.push_back(all[i].t);
    q.push_back(std::isfinite(all[i].q) ? json(all[i].q) : json(nullptr));
    qr.push_back(all[i].q_ref);
  }
  return {{"t", t}, {"q", q}, {"q_ref", qr}};
}

}  // namespace doblab::dashboard
