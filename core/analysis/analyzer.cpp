#include "core/analysis/analyzer.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/analysis/closed_forms.hpp"
#include "core/base/number_text.hpp"

namespace doblab::analysis {

namespace {

using nlohmann::json;

json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json finite_json(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json omega_json(const std::optional<double>& theta, double ts) {
  return theta ? json(*theta / ts) : json(nullptr);
}

json margins_json(const Margins& m, double ts) {
  return json{{"gain_margin", opt_json(m.gain_margin)},
              {"gain_margin_db", m.gain_margin ? json(20.0 * std::log10(*m.gain_margin)) : json(nullptr)},
              {"gain_margin_omega", omega_json(m.gain_margin_theta, ts)},
              {"gain_margin_lower", opt_json(m.gain_margin_lower)},
              {"gain_margin_lower_db",
               m.gain_margin_lower ? json(20.0 * std::log10(*m.gain_margin_lower)) : json(nullptr)},
              {"gain_margin_lower_omega", omega_json(m.gain_margin_lower_theta, ts)},
              {"phase_margin_deg", opt_json(m.phase_margin_deg)},
              {"phase_margin_omega", omega_json(m.phase_margin_theta, ts)},
              {"delay_margin_samples", opt_json(m.delay_margin_samples)}};
}

json poles_json(const std::vector<Pole>& poles) {
  json a = json::array();
  for (const auto& p : poles) a.push_back(pole_json(p));
  return a;
}

std::string fmt(double v, int precision = 6) { return write_number_text(v, precision); }

std::string fmt(const std::optional<double>& v, const char* none = "none") { return v ? fmt(*v) : none; }

std::string fmt_pole(const Pole& p) {
  if (p.imag() == 0.0) return fmt(p.real());
  return fmt(p.real()) + (p.imag() < 0 ? " - " : " + ") + fmt(std::abs(p.imag())) + "j";
}

std::string fmt_intervals(const std::vector<StableInterval>& v) {
  if (v.empty()) return "none (unstable everywhere in the scan)";
  std::ostringstream o;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k > 0) o << " ∪ ";
    o << "(" << fmt(v[k].lo, 10) << ", " << (v[k].hi ? fmt(*v[k].hi, 10) : std::string("∞")) << ")";
  }
  return o.str();
}

}  // namespace

json pole_json(const Pole& p) { return json::array({p.real(), p.imag()}); }

json intervals_json(const std::vector<StableInterval>& intervals) {
  json a = json::array();
  for (const auto& i : intervals) a.push_back(json::array({i.lo, opt_json(i.hi)}));
  return a;
}

void check_analysis_range(const LoopParams& p) {
  auto fail = [](const std::string& key, const std::string& what) { throw AnalysisRangeError(key, what); };
  if (!(p.position_delay.whole >= 0 && p.position_delay.whole <= kMaxPositionDelaySamples &&
        p.position_delay.fraction >= 0.0 && p.position_delay.fraction < 1.0)) {
    fail("plant.sensor.position_delay", "plant.sensor.position_delay = " + fmt(p.position_delay.total()) + " samples: the analysis handles samples 0.." +
         std::to_string(kMaxPositionDelaySamples) + ", fraction [0, 1)");
  }
  if (!(p.delay_samples >= 0.0 && p.delay_samples <= kMaxAnalysisDelaySamples)) {
    fail("network", "loop delay network.state_delay + network.command_delay = " + fmt(p.delay_samples) +
         " samples: the analysis handles 0.." + fmt(kMaxAnalysisDelaySamples) + " samples");
  }
  // A loop the structural form cannot take (a position delay beyond its core) is one dense
  // eigenproblem per stability test, cubic in its states: 108 states took 11 s here, a position
  // delay of 50.5 with a loop delay of 400 more than 100 s. At most kMaxDenseStates.
  if (const PlantModel plant = plant_model(p, true); !structured(plant)) {
    const int states = dense_states(plant);
    if (states > kMaxDenseStates) {
      fail("plant.sensor.position_delay", "plant.sensor.position_delay = " + fmt(p.position_delay.total()) + " samples with a loop delay of " +
           fmt(p.delay_samples) + " samples: one dense eigenproblem of " + std::to_string(states) +
           " states per stability test (a position delay over the structural core keeps the loop dense); the analysis "
           "takes at most " + std::to_string(kMaxDenseStates) + " states, about 10 s");
    }
  }
  // x = α·g·T_s beyond 1e6 is a loop unstable by orders of magnitude; beyond it the matrices
  // lose every digit (a 1e308 bandwidth overflows them).
  if (!(std::isfinite(p.x()) && p.x() > 0.0 && p.x() <= 1e6)) {
    fail("controller.dob.bandwidth", "x = α·g_DOb·T_s = " + fmt(p.x()) + " (α = " + fmt(p.alpha) + ", controller.dob.bandwidth = " +
         fmt(p.dob_bandwidth) + "): the analysis handles 0 < x <= 1e6");
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"controller.pd.kp", p.kp}, {"controller.pd.kd", p.kd},
                                {"sample_time", p.sample_time}}) {
    if (!(std::isfinite(v) && std::abs(v) <= 1e12)) fail(name, std::string(name) + " = " + fmt(v) + ": must be finite, |v| <= 1e12");
  }
  if (p.velocity_bandwidth && !(std::isfinite(*p.velocity_bandwidth) && *p.velocity_bandwidth * p.sample_time <= 1e6))
    fail("plant.sensor.velocity_bandwidth", "plant.sensor.velocity_bandwidth = " + fmt(*p.velocity_bandwidth) + ": g_v·T_s must be <= 1e6");
}

// Largest x (α varied at the configured g) with the inner loop stable and ‖S_i‖∞ (or ‖T_i‖∞)
// ≤ limit: log scan of x on [1e-4, 4], bisection to 1e-9 relative. Dense loops only.
std::optional<double> inner_x_limit(const LoopParams& p, const PlantModel& plant, bool sensitivity, double limit) {
  if (structured(plant)) return std::nullopt;
  const auto grid = frequency_grid(1e-8, 200, 200);
  auto ok = [&](double x) {
    LoopParams q = p;
    q.alpha = x / (p.dob_bandwidth * p.sample_time);
    if (!is_stable(inner_poles(q, plant))) return false;
    const Response loop = loop_gain(q, LoopBreak::inner_open, plant);
    const Peak peak = sensitivity ? sensitivity_peak(loop, grid) : complementary_peak(loop, grid);
    return peak.value <= limit * (1.0 + 1e-12);
  };
  constexpr int kPoints = 48;
  const double lo = 1e-4, hi = 4.0;
  double last_ok = 0.0;
  for (int i = 0; i <= kPoints; ++i) {
    const double x = lo * std::pow(hi / lo, double(i) / kPoints);
    if (ok(x)) {
      last_ok = x;
      continue;
    }
    if (last_ok == 0.0) return 0.0;
    double a = last_ok, b = x;
    while (b / a - 1.0 > 1e-9) {
      const double m = std::sqrt(a * b);
      (ok(m) ? a : b) = m;
    }
    return a;
  }
  return last_ok;
}

InnerLoopResult analyze_inner(const LoopParams& p, const AnalysisOptions& o) {
  InnerLoopResult r;
  const PlantModel plant = plant_model(p, false);
  r.poles = inner_poles(p, plant);
  r.pole = r.poles.empty() ? Pole(0.0, 0.0) : r.poles.front();
  r.stable = is_stable(r.poles);
  // Oscillatory: the dominant pole rings faster than a quarter of the sampling rate
  // (|∠p| > π/2); paper variant: p = 1 − x < 0 ⇔ x > 1.
  r.oscillatory = r.pole.real() < 0.0;
  const Response loop = loop_gain(p, LoopBreak::inner_open, plant);
  const auto grid = frequency_grid(1e-8);
  r.s_peak = sensitivity_peak(loop, grid);
  r.t_peak = complementary_peak(loop, grid);
  r.bode_integral = bode_integral(loop);

  const double x = p.x();
  r.closed_form_applies =
      p.dob_variant == DobVariant::paper && !p.velocity_bandwidth && p.delay_samples == 0.0 && p.viscous_rate == 0.0;
  r.s_peak_closed_form = closed_form::sensitivity_peak(x);
  r.t_peak_closed_form = closed_form::complementary_peak(x);
  r.eq13_x_max = closed_form::eq13_x_max(o.gamma_s);
  r.eq14_x_max = closed_form::eq14_x_max(o.gamma_t);
  if (r.closed_form_applies) {
    r.eq13_x_max_loop = r.eq13_x_max;
    r.eq14_x_max_loop = r.eq14_x_max;
  } else {
    r.eq13_x_max_loop = inner_x_limit(p, plant, true, 1.0 / o.gamma_s);
    r.eq14_x_max_loop = inner_x_limit(p, plant, false, 1.0 / o.gamma_t);
  }
  r.x_max = r.eq13_x_max_loop && r.eq14_x_max_loop ? std::min(*r.eq13_x_max_loop, *r.eq14_x_max_loop)
                                                   : std::min(r.eq13_x_max, r.eq14_x_max);
  r.g_max = r.x_max / (p.alpha * p.sample_time);
  r.alpha_max = r.x_max / (p.dob_bandwidth * p.sample_time);
  const double slack = 1.0 + 1e-12;
  r.eq13_holds = r.stable && r.s_peak.value <= slack / o.gamma_s;
  r.eq14_holds = r.stable && r.t_peak.value <= slack / o.gamma_t;
  return r;
}

OuterLoopResult analyze_outer(const LoopParams& p) {
  OuterLoopResult r;
  const PlantModel plant = plant_model(p, true);
  r.poles = outer_poles(p, plant);
  r.max_pole_modulus = max_modulus(r.poles);
  r.stable = outer_stable(p, plant);  // = is_stable(poles); long delays: the argument principle
  r.dominant = dominant_mode(r.poles, p.sample_time);
  const Response position = loop_gain(p, LoopBreak::position, plant);
  const Response input = loop_gain(p, LoopBreak::plant_input, plant);
  const auto grid = frequency_grid(1e-6);
  r.s_peak = sensitivity_peak(position, grid);
  r.s_peak_input = sensitivity_peak(input, grid);
  r.position = loop_margins(position, grid);
  r.input = loop_margins(input, grid);
  return r;
}

IntervalScan alpha_scan(const LoopParams& p) {
  IntervalScan s;
  s.min = 1e-6;
  // 100× the α of x = 2, finite whatever g·T_s (a bandwidth of 1e-308 rad/s made it inf);
  // 1e15 is far past any α the loader takes (1e6).
  s.max = std::clamp(100.0 * 2.0 / (p.dob_bandwidth * p.sample_time), 1e4, 1e15);
  return s;
}

IntervalScan g_scan(const LoopParams& p) {
  IntervalScan s;
  s.min = 1e-2;
  s.max = std::clamp(100.0 * 2.0 / (p.alpha * p.sample_time), 1e8, 1e20);
  return s;
}

std::vector<StableInterval> discrete_alpha_intervals(const LoopParams& p) {
  const PlantModel plant = plant_model(p, true);
  return stable_intervals(
      [&](double a) {
        LoopParams q = p;
        q.alpha = a;
        return outer_stable(q, plant);
      },
      alpha_scan(p));
}

std::vector<StableInterval> discrete_g_intervals(const LoopParams& p) {
  const PlantModel plant = plant_model(p, true);
  return stable_intervals(
      [&](double g) {
        LoopParams q = p;
        q.dob_bandwidth = g;
        return outer_stable(q, plant);
      },
      g_scan(p));
}

AnalysisResult analyze(const Scenario& s, const AnalysisOptions& o) {
  if (s.robot) throw std::invalid_argument("robot: each joint is analysed by analyze_joints (workspace.hpp)");
  if (!(o.gamma_s > 0.0 && o.gamma_s < 1.0)) throw std::invalid_argument("gamma_s must be in (0, 1)");
  if (!(o.gamma_t > 0.0 && o.gamma_t < 1.0)) throw std::invalid_argument("gamma_t must be in (0, 1)");
  AnalysisResult r;
  r.scenario = s;
  r.options = o;
  r.loop = LoopParams::from(s);
  check_analysis_range(r.loop);
  const LoopParams& p = r.loop;
  r.alpha = p.alpha;
  r.x = p.x();
  r.inner = analyze_inner(p, o);
  r.outer = analyze_outer(p);
  r.alpha_intervals = discrete_alpha_intervals(p);
  r.g_intervals = discrete_g_intervals(p);

  // "largest x ⇒ g" must agree with the delay-aware stable intervals.
  if (const auto gi = interval_containing(r.g_intervals, p.dob_bandwidth); gi && gi->hi && *gi->hi < r.inner.g_max) {
    r.inner.g_max = *gi->hi;
    r.inner.g_max_limited_by = "outer-loop stability (g interval)";
  } else if (!gi) {
    r.inner.g_max_limited_by = "Eq. 13/14 (the configured g is not in a stable interval)";
  }
  if (const auto ai = interval_containing(r.alpha_intervals, p.alpha); ai && ai->hi && *ai->hi < r.inner.alpha_max) {
    r.inner.alpha_max = *ai->hi;
    r.inner.alpha_max_limited_by = "outer-loop stability (α interval)";
  } else if (!ai) {
    r.inner.alpha_max_limited_by = "Eq. 13/14 (the configured α is not in a stable interval)";
  }

  const continuous::ContinuousLoop c = continuous::ContinuousLoop::from(p);
  r.continuous.eq6_holds = continuous::eq6_holds(c);
  r.continuous.eq6_alpha_min = c.g > 0 ? closed_form::eq6_alpha_min(c.g, c.kp, c.kd) : 0.0;
  r.continuous.stable = continuous::stable(c);
  r.continuous.poles = continuous::poles(c);
  r.continuous.peaks = continuous::peaks(c);
  r.continuous.alpha_intervals = stable_intervals(
      [&](double a) {
        continuous::ContinuousLoop q = c;
        q.alpha = a;
        return continuous::stable(q);
      },
      alpha_scan(p));
  if (c.g > 0) {
    r.continuous.g_intervals = stable_intervals(
        [&](double g) {
          continuous::ContinuousLoop q = c;
          q.g = g;
          return continuous::stable(q);
        },
        g_scan(p));
  }

  // Failing constraints, in words.
  auto& f = r.flags;
  if (!r.inner.stable) {
    f.push_back("inner (DOb) loop unstable: |pole| = " + fmt(std::abs(r.inner.pole)) + " ≥ 1" +
                (r.inner.closed_form_applies ? " (x = " + fmt(r.x) + " ≥ 2)" : ""));
  } else if (r.inner.oscillatory) {
    f.push_back("inner (DOb) loop oscillatory: dominant pole " + fmt_pole(r.inner.pole) +
                (r.inner.closed_form_applies ? " (x = " + fmt(r.x) + " > 1)" : ""));
  }
  auto eq_flag = [&](const char* eq, const char* norm, const Peak& peak, double gamma, const std::optional<double>& loop_x,
                     double closed_x, const char* g) {
    std::string text = std::string(eq) + " violated: ";
    if (!r.inner.stable) {
      text += "the inner loop is unstable (" + std::string(norm) + " = " + fmt(peak.value) +
              " of an unstable loop is no robustness bound)";
    } else {
      text += std::string(norm) + " = " + fmt(peak.value) + " > 1/" + g + " = " + fmt(1.0 / gamma);
    }
    if (loop_x) {
      text += " (needs x ≤ " + fmt(*loop_x) + (r.inner.closed_form_applies ? "" : " for this loop") + ", x = " + fmt(r.x) + ")";
    } else {
      text += " (closed form x ≤ " + fmt(closed_x) + " holds only without delay and filter; x = " + fmt(r.x) + ")";
    }
    f.push_back(text);
  };
  if (!r.inner.eq13_holds) eq_flag("Eq. 13", "‖S_i‖∞", r.inner.s_peak, o.gamma_s, r.inner.eq13_x_max_loop, r.inner.eq13_x_max, "Γ_S");
  if (!r.inner.eq14_holds) eq_flag("Eq. 14", "‖T_i‖∞", r.inner.t_peak, o.gamma_t, r.inner.eq14_x_max_loop, r.inner.eq14_x_max, "Γ_T");
  if (!r.outer.stable) {
    f.push_back("outer (position) loop unstable: max |pole| = " + fmt(r.outer.max_pole_modulus) + " ≥ 1");
  }
  if (r.continuous.stable && !r.outer.stable) {
    f.push_back("continuous-time analysis predicts stability, the discrete-time loop is unstable");
  }
  if (!r.continuous.eq6_holds) f.push_back("Eq. 6 (continuous Routh condition) violated: α ≤ " + fmt(r.continuous.eq6_alpha_min));
  return r;
}

json to_json(const AnalysisResult& r) {
  const LoopParams& p = r.loop;
  const double ts = p.sample_time;
  const SampleDelay delay = SampleDelay::from_samples(p.delay_samples);
  const std::string filter =
      !p.velocity_bandwidth ? "ideal" : (p.velocity_filter == VelocityFilter::digital ? "digital" : "analog");
  json model{{"sample_time", ts},
             {"g_dob", p.dob_bandwidth},
             {"kp", p.kp},
             {"kd", p.kd},
             {"dob_variant", to_string(p.dob_variant)},
             {"derivative_on", to_string(p.derivative_on)},
             {"velocity_filter", filter},
             {"velocity_bandwidth", opt_json(p.velocity_bandwidth)},
             {"delay_samples", p.delay_samples},
             {"delay_whole_samples", delay.whole},
             {"delay_fraction", delay.fraction},
             {"position_delay_samples", p.position_delay.total()},
             {"position_delay", "q to the PD is q(t_k − (d+f)·T_s), exact ZoH; the DOb's velocity is current"},
             {"outer_break", "position (Eq. 15); S_peak_input and outer.input: plant input (command)"},
             {"viscous_rate", p.viscous_rate},
             {"outside_model", outside_linear_model(r.scenario)},
             {"ignored", json::array({"Coulomb friction", "load (an input: no effect on the poles)", "current limit", "noise",
                                      "quantisation", "jitter spread (its mean is in delay_samples)", "loss"})}};
  const auto& in = r.inner;
  json pole = in.pole.imag() == 0.0 ? json(in.pole.real()) : pole_json(in.pole);
  json inner{{"stable", in.stable},
             {"oscillatory", in.oscillatory},
             {"pole", pole},
             {"poles", poles_json(in.poles)},
             {"S_peak", finite_json(in.s_peak.value)},
             {"S_peak_omega", in.s_peak.theta / ts},
             {"T_peak", finite_json(in.t_peak.value)},
             {"T_peak_omega", in.t_peak.theta / ts},
             {"closed_form",
              {{"applies", in.closed_form_applies},
               {"pole", closed_form::inner_pole(r.x)},
               {"S_peak", finite_json(in.s_peak_closed_form)},
               {"T_peak", finite_json(in.t_peak_closed_form)}}},
             {"bode_integral", in.bode_integral},
             {"gamma_s", r.options.gamma_s},
             {"gamma_t", r.options.gamma_t},
             {"eq13", {{"holds", in.eq13_holds}, {"x_max", in.eq13_x_max}, {"x_max_loop", opt_json(in.eq13_x_max_loop)}}},
             {"eq14", {{"holds", in.eq14_holds}, {"x_max", in.eq14_x_max}, {"x_max_loop", opt_json(in.eq14_x_max_loop)}}},
             {"x_max", in.x_max},
             {"g_max", in.g_max},
             {"g_max_limited_by", in.g_max_limited_by},
             {"alpha_max", in.alpha_max},
             {"alpha_max_limited_by", in.alpha_max_limited_by}};
  const auto& out = r.outer;
  json outer{{"poles", poles_json(out.poles)},
             {"max_pole_modulus", out.max_pole_modulus},
             {"stable", out.stable},
             {"S_peak", finite_json(out.s_peak.value)},
             {"S_peak_omega", out.s_peak.theta / ts},
             {"S_peak_input", finite_json(out.s_peak_input.value)},
             {"S_peak_input_omega", out.s_peak_input.theta / ts}};
  const auto& dm = out.dominant;
  const auto ten = dm.samples_to_change(10.0);
  outer["dominant"] = json{{"pole", pole_json(dm.pole)},
                           {"growth_rate_per_sample", finite_json(dm.growth_rate)},
                           {"zeta", dm.zeta},
                           {"omega_n", dm.omega_n},
                           {"time_constant", opt_json(dm.time_constant)},
                           {"samples_to_change_10x", opt_json(ten)},
                           {"seconds_to_change_10x", ten ? json(*ten * ts) : json(nullptr)}};
  const json position_margins = margins_json(out.position, ts);
  for (const auto& [key, value] : position_margins.items()) outer[key] = value;
  outer["delay_margin_samples"] = opt_json(out.input.delay_margin_samples);
  // Which loop break each top-level margin is taken at.
  outer["margin_breaks"] = json{{"gain_margin", "position"},
                                {"gain_margin_lower", "position"},
                                {"phase_margin_deg", "position"},
                                {"S_peak", "position"},
                                {"S_peak_input", "plant_input"},
                                {"delay_margin_samples", "plant_input"}};
  outer["position_break"] = margins_json(out.position, ts);
  outer["input_break"] = margins_json(out.input, ts);
  const auto& c = r.continuous;
  json cont{{"eq6_holds", c.eq6_holds},
            {"eq6_alpha_min", c.eq6_alpha_min},
            {"stable", c.stable},
            {"poles", poles_json(c.poles)},
            {"S_i_peak", finite_json(c.peaks.inner_s.value)},
            {"T_i_peak", finite_json(c.peaks.inner_t.value)},
            {"S_o_peak", finite_json(c.peaks.outer_s.value)},
            {"intervals", {{"alpha", intervals_json(c.alpha_intervals)}, {"g_dob", intervals_json(c.g_intervals)}}}};
  return json{{"command", "analyze"},
              {"scenario", r.scenario.name},
              {"source", r.scenario.source_file},
              {"model", model},
              {"alpha", r.alpha},
              {"x", r.x},
              {"inner", inner},
              {"outer", outer},
              {"continuous", cont},
              {"intervals", {{"alpha", intervals_json(r.alpha_intervals)}, {"g_dob", intervals_json(r.g_intervals)}}},
              {"flags", r.flags}};
}

std::string human_report(const AnalysisResult& r) {
  const LoopParams& p = r.loop;
  const double ts = p.sample_time;
  const SampleDelay delay = SampleDelay::from_samples(p.delay_samples);
  std::ostringstream o;
  o << "doblab analyze: " << r.scenario.name << "\n";
  o << "  T_s = " << fmt(ts) << " s, α = " << fmt(r.alpha) << ", g_DOb = " << fmt(p.dob_bandwidth)
    << " rad/s, x = αgT_s = " << fmt(r.x) << ", K_P = " << fmt(p.kp) << ", K_D = " << fmt(p.kd) << "\n";
  o << "  DOb " << to_string(p.dob_variant) << ", derivative on " << to_string(p.derivative_on) << ", velocity "
    << (!p.velocity_bandwidth ? std::string("ideal")
                              : std::string(to_string(p.velocity_filter)) + " g_v = " + fmt(*p.velocity_bandwidth))
    << ", loop delay " << fmt(p.delay_samples) << " samples (" << delay.whole << " + " << fmt(delay.fraction)
    << ", exact ZoH)";
  if (p.position_delay.total() > 0.0) {
    o << ", position delay " << fmt(p.position_delay.total()) << " samples (" << p.position_delay.whole << " + "
      << fmt(p.position_delay.fraction) << ": z^−d·L_o, the PD's position only)";
  }
  o << "\n";
  if (p.viscous_rate != 0.0) o << "  plant K_τ/(J_m s² + b s): viscous friction b/J_m = " << fmt(p.viscous_rate) << " 1/s is in G_P\n";
  const auto outside = outside_linear_model(r.scenario);
  o << "  outside the linear model: ";
  if (outside.empty()) o << "nothing this scenario configures";
  for (std::size_t i = 0; i < outside.size(); ++i) o << (i ? "; " : "") << outside[i];
  o << " (loads are inputs and do not move the poles; the jitter's mean is in the loop delay)\n\n";

  const auto& in = r.inner;
  o << "inner loop (DOb, Eq. 7)\n";
  o << "  " << (in.stable ? "stable" : "UNSTABLE") << (in.oscillatory ? ", oscillatory" : ", not oscillatory")
    << "; dominant pole " << fmt_pole(in.pole) << " (|p| = " << fmt(std::abs(in.pole)) << ")\n";
  o << "  ‖S_i‖∞ = " << fmt(in.s_peak.value, 10) << " at ω = " << fmt(in.s_peak.theta / ts) << " rad/s"
    << "   closed form 2/|x−2| = " << fmt(in.s_peak_closed_form, 10) << (in.closed_form_applies ? "" : " (n/a)") << "\n";
  o << "  ‖T_i‖∞ = " << fmt(in.t_peak.value, 10) << " at ω = " << fmt(in.t_peak.theta / ts) << " rad/s"
    << "   closed form max(1, x/|x−2|) = " << fmt(in.t_peak_closed_form, 10)
    << (in.closed_form_applies ? "" : " (n/a)") << "\n";
  o << "  Bode integral (Eq. 8) ∫ln|S_i|dθ over [−π, π] = " << fmt(in.bode_integral) << "\n";
  auto eq_line = [&](const char* eq, const char* g, double gamma, bool holds, const std::optional<double>& loop_x,
                     double closed_x) {
    o << "  " << eq << " (" << g << " = " << fmt(gamma) << "): " << (holds ? "holds" : "VIOLATED") << " at x = " << fmt(r.x);
    if (in.closed_form_applies) {
      o << ", needs x ≤ " << fmt(closed_x) << "\n";
    } else {
      o << ", needs x ≤ " << (loop_x ? fmt(*loop_x) : std::string("n/a (delay > 8 samples)"))
        << " for this loop (closed form x ≤ " << fmt(closed_x) << " assumes no delay/filter)\n";
    }
  };
  eq_line("Eq. 13", "Γ_S", r.options.gamma_s, in.eq13_holds, in.eq13_x_max_loop, in.eq13_x_max);
  eq_line("Eq. 14", "Γ_T", r.options.gamma_t, in.eq14_holds, in.eq14_x_max_loop, in.eq14_x_max);
  o << "  largest x = " << fmt(in.x_max) << "  ⇒  g_DOb ≤ " << fmt(in.g_max) << " rad/s at this α (" << in.g_max_limited_by
    << "),  α ≤ " << fmt(in.alpha_max) << " at this g_DOb (" << in.alpha_max_limited_by << ")\n\n";

  const auto& out = r.outer;
  o << "outer loop (position)\n";
  o << "  " << (out.stable ? "stable" : "UNSTABLE") << ", max |pole| = " << fmt(out.max_pole_modulus, 10) << "\n";
  {
    const auto& dm = out.dominant;
    const auto ten = dm.samples_to_change(10.0);
    o << "  dominant pole " << fmt_pole(dm.pole) << ": ζ = " << fmt(dm.zeta, 4) << ", ω_n = " << fmt(dm.omega_n, 5)
      << " rad/s, time constant " << fmt(dm.time_constant, "∞") << " s, ln|p| = " << fmt(dm.growth_rate, 4)
      << "/sample\n";
    if (ten) {
      o << "  " << (dm.growth_rate > 0 ? "grows" : "decays") << " 10× in " << fmt(*ten, 6) << " samples ("
        << fmt(*ten * ts, 6) << " s)"
        << (dm.growth_rate > 0 ? ": a run must last at least this long to show the instability" : "") << "\n";
    }
  }
  o << "  poles:";
  const std::size_t shown = std::min<std::size_t>(out.poles.size(), 24);
  for (std::size_t i = 0; i < shown; ++i) o << "  " << fmt_pole(out.poles[i]);
  if (shown < out.poles.size()) o << "  … (" << out.poles.size() - shown << " more in --json)";
  o << "\n";
  auto margins = [&](const char* name, const Margins& m, const Peak& s) {
    o << "  " << name << ": ‖S‖∞ = " << fmt(s.value) << " at ω = " << fmt(s.theta / ts) << " rad/s\n";
    o << "    gain margin " << (m.gain_margin ? fmt(*m.gain_margin) + " (" + fmt(20 * std::log10(*m.gain_margin)) +
                                                    " dB) at ω = " + fmt(*m.gain_margin_theta / ts) + " rad/s"
                                              : std::string("∞"));
    if (m.gain_margin_lower) {
      o << ", gain reduction margin " << fmt(*m.gain_margin_lower) << " (" << fmt(20 * std::log10(*m.gain_margin_lower))
        << " dB) at ω = " << fmt(*m.gain_margin_lower_theta / ts) << " rad/s";
    }
    o << "\n    phase margin "
      << (m.phase_margin_deg ? fmt(*m.phase_margin_deg) + "° at ω = " + fmt(*m.phase_margin_theta / ts) + " rad/s"
                             : std::string("none (|L| never crosses 1)"))
      << ", delay margin " << fmt(m.delay_margin_samples, "∞") << " samples\n";
  };
  margins("position break (Eq. 15, L_o = C·C_i·G_P)", out.position, out.s_peak);
  margins("plant-input break (command; the JSON's delay_margin_samples is this one)", out.input, out.s_peak_input);
  o << "\n";

  const auto& c = r.continuous;
  o << "continuous time (Eq. 1–6, no sampling, no delay)\n";
  o << "  Eq. 6 " << (c.eq6_holds ? "holds" : "VIOLATED") << " (α > " << fmt(c.eq6_alpha_min) << "); loop "
    << (c.stable ? "stable" : "UNSTABLE") << "; ‖S_i‖∞ = " << fmt(c.peaks.inner_s.value)
    << ", ‖T_i‖∞ = " << fmt(c.peaks.inner_t.value) << ", ‖S_o‖∞ = " << fmt(c.peaks.outer_s.value) << "\n";
  o << "  stable α: " << fmt_intervals(c.alpha_intervals) << "\n";
  o << "  stable g_DOb: " << fmt_intervals(c.g_intervals) << "\n\n";

  o << "stable intervals (discrete, with the loop delay)\n";
  o << "  α at g_DOb = " << fmt(p.dob_bandwidth) << ": " << fmt_intervals(r.alpha_intervals) << "\n";
  o << "  g_DOb at α = " << fmt(r.alpha) << ": " << fmt_intervals(r.g_intervals) << "\n\n";
  if (r.flags.empty()) {
    o << "verdict: every constraint met\n";
  } else {
    o << "verdict: " << r.flags.size() << " failing constraint(s)\n";
    for (const auto& f : r.flags) o << "  ✗ " << f << "\n";
  }
  return o.str();
}

}  // namespace doblab::analysis
