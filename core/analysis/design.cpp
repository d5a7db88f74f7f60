#include "core/analysis/design.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/closed_forms.hpp"
#include "core/base/number_text.hpp"

namespace doblab::analysis {

namespace {

// The loop at α = J_mn/J_m for a true inertia J_m (which sets β = b/J_m of viscous friction).
LoopParams loop_for(const DesignRequest& r, double g, double alpha, double jm) {
  LoopParams p;
  p.sample_time = r.sample_time;
  p.alpha = alpha;
  p.dob_bandwidth = g;
  p.kp = r.kp;
  p.kd = r.kd;
  p.delay_samples = r.delay_samples;
  p.viscous_rate = r.viscous / jm;
  return p;
}

// The stable α intervals of the outer loop at g for the true inertia J_m, scanned up to
// 1.25·alpha_cap.
std::vector<StableInterval> alpha_intervals(const DesignRequest& r, double g, double jm, double alpha_cap) {
  const LoopParams p = loop_for(r, g, 1.0, jm);
  const PlantModel plant = plant_model(p, true);
  IntervalScan scan;
  scan.min = 1e-7 * alpha_cap;
  scan.max = 1.25 * alpha_cap;
  scan.points_per_decade = 20;
  return stable_intervals(
      [&](double a) {
        LoopParams q = p;
        q.alpha = a;
        return outer_stable(q, plant);
      },
      scan);
}

double x_max_of(const DesignRequest& r) {
  return std::min(closed_form::eq13_x_max(r.gamma_s), closed_form::eq14_x_max(r.gamma_t));
}

}  // namespace

// Eq. 13/14 x limit at g: the closed form, or this loop's numerical one (delay included).
double inner_x_cap(const DesignRequest& r, double g) {
  if (!r.numerical_inner) return x_max_of(r);
  const LoopParams p = loop_for(r, g, 1.0, r.inertia_lo);  // the largest α is at J_lo
  const PlantModel velocity = plant_model(p, false);
  const auto xs = inner_x_limit(p, velocity, true, 1.0 / r.gamma_s);
  const auto xt = inner_x_limit(p, velocity, false, 1.0 / r.gamma_t);
  if (!xs || !xt) return x_max_of(r);
  return std::min(*xs, *xt);
}

std::optional<InertiaRange> admissible_nominal_inertia(const DesignRequest& r, double g) {
  const double x_cap = inner_x_cap(r, g);
  if (!(x_cap > 0.0)) return std::nullopt;
  const double keep = 1.0 - r.margin;
  const double alpha_cap = keep * x_cap / (g * r.sample_time);  // Eq. 13/14 at the largest α
  // The smallest α = J_mn/J_hi meets the lower end of an interval at J_hi, the largest
  // J_mn/J_lo the upper end at J_lo; without viscous friction both are the same intervals.
  const auto at_hi = alpha_intervals(r, g, r.inertia_hi, alpha_cap);
  const auto at_lo = r.viscous == 0.0 || r.inertia_lo == r.inertia_hi ? at_hi : alpha_intervals(r, g, r.inertia_lo, alpha_cap);
  std::optional<InertiaRange> best;
  for (const auto& i : at_hi) {
    for (const auto& j : at_lo) {
      if (!(i.lo < j.hi.value_or(std::numeric_limits<double>::infinity()) &&
            j.lo < i.hi.value_or(std::numeric_limits<double>::infinity()))) continue;  // not the same interval
      const double hi_alpha = std::min(j.hi ? keep * *j.hi : alpha_cap, alpha_cap);
      InertiaRange range{r.inertia_hi * i.lo * (1.0 + r.margin), r.inertia_lo * hi_alpha};
      // The open end at the scan floor (lo = 0) still needs a positive J_mn.
      if (i.lo == 0.0) range.lo = r.inertia_hi * 1e-7 * alpha_cap;
      if (range.hi > range.lo && (!best || range.hi / range.lo > best->hi / best->lo)) best = range;
    }
  }
  return best;
}

DesignResult design(const DesignRequest& r) {
  if (!(r.sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
  if (!(r.inertia_lo > 0 && r.inertia_hi >= r.inertia_lo)) throw std::invalid_argument("need 0 < LO <= HI");
  if (!(r.gamma_s > 0 && r.gamma_s < 1) || !(r.gamma_t > 0 && r.gamma_t < 1))
    throw std::invalid_argument("gamma must be in (0, 1)");
  if (!(r.margin >= 0.0 && r.margin < 0.5)) throw std::invalid_argument("margin must be in [0, 0.5)");
  if (!(r.delay_samples >= 0 && r.delay_samples <= kMaxDesignDelaySamples))
    throw std::invalid_argument("delay must be in [0, 50] samples");
  if (r.max_bandwidth && !(*r.max_bandwidth > 0 && *r.max_bandwidth * r.sample_time <= kMaxDesignBandwidthTs))
    throw std::invalid_argument("max bandwidth must be in (0, 100/T_s]");
  DesignResult d;
  d.request = r;
  d.x_max = x_max_of(r);
  const double cap = r.max_bandwidth.value_or(1.0 / r.sample_time);
  auto feasible = [&](double g) { return admissible_nominal_inertia(r, g).has_value(); };

  // Log scan from cap/1e6 upwards: the largest feasible grid point, then bisection.
  const int points = 6 * 10;
  const double lo = cap * 1e-6;
  bool any_ok = false;
  bool bad_after_ok = false;
  double last_ok = 0.0;
  double first_bad_after = 0.0;
  for (int i = 0; i <= points; ++i) {
    const double g = lo * std::pow(cap / lo, double(i) / points);
    if (feasible(g)) {
      any_ok = true;
      last_ok = g;
      bad_after_ok = false;
    } else if (any_ok && !bad_after_ok) {
      bad_after_ok = true;
      first_bad_after = g;
    }
  }
  if (!any_ok) return d;
  d.feasible = true;
  if (!bad_after_ok) {
    d.g_max = cap;
    d.limited_by_cap = true;
  } else {
    double a = last_ok;
    double b = first_bad_after;
    while (b / a - 1.0 > 1e-9) {
      const double m = std::sqrt(a * b);
      (feasible(m) ? a : b) = m;
    }
    d.g_max = a;
  }
  d.range_at_g_max = admissible_nominal_inertia(r, d.g_max);
  d.g_design = r.bandwidth_margin * d.g_max;
  d.range_at_design = admissible_nominal_inertia(r, d.g_design);
  if (!d.range_at_design) {
    d.g_design = d.g_max;
    d.range_at_design = d.range_at_g_max;
  }
  if (!d.range_at_design) return d;
  d.range_ratio = d.range_at_design->hi / d.range_at_design->lo;
  // Phase lead at every inertia: the part of the range above J_hi/(1+g·T_s), when there is one.
  d.phase_lead_min_inertia = r.inertia_hi / (1.0 + d.g_design * r.sample_time);
  InertiaRange search = *d.range_at_design;
  const double lead_lo = d.phase_lead_min_inertia * (1.0 + kPhaseLeadMargin);
  d.phase_lead = lead_lo < search.hi;
  if (d.phase_lead) search.lo = std::max(search.lo, lead_lo);
  d.nominal_inertia = std::sqrt(search.lo * search.hi);
  auto inertia = [&](int i) { return r.inertia_lo * std::pow(r.inertia_hi / r.inertia_lo, i / 8.0); };
  if (r.minimise_worst_sensitivity && search.hi / search.lo > 1.0 + 1e-9) {
    // Worst ‖S_o‖∞ over the 9 inertias as a function of J_mn: 17-point log scan inside the
    // range, then golden section (in log J_mn) between the best point's neighbours.
    const auto grid = frequency_grid(1e-6, 300, 300);
    auto worst_so = [&](double jmn) {
      double w = 0.0;
      for (int i = 0; i <= 8; ++i) {
        const LoopParams p = loop_for(r, d.g_design, jmn / inertia(i), inertia(i));
        if (!is_stable(outer_poles(p))) return std::numeric_limits<double>::infinity();
        w = std::max(w, sensitivity_peak(loop_gain(p, LoopBreak::position, plant_model(p, true)), grid).value);
      }
      return w;
    };
    const double l0 = std::log(search.lo), l1 = std::log(search.hi);
    const int n = 17;
    int best = 1;
    double best_v = std::numeric_limits<double>::infinity();
    for (int i = 1; i < n - 1; ++i) {
      const double v = worst_so(std::exp(l0 + (l1 - l0) * i / (n - 1)));
      if (v < best_v) {
        best_v = v;
        best = i;
      }
    }
    double a = l0 + (l1 - l0) * (best - 1) / (n - 1), b = l0 + (l1 - l0) * (best + 1) / (n - 1);
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - gr * (b - a), e = a + gr * (b - a);
    double fc = worst_so(std::exp(c)), fe = worst_so(std::exp(e));
    for (int it = 0; it < 30; ++it) {
      if (fc < fe) {
        b = e;
        e = c;
        fe = fc;
        c = b - gr * (b - a);
        fc = worst_so(std::exp(c));
      } else {
        a = c;
        c = e;
        fc = fe;
        e = a + gr * (b - a);
        fe = worst_so(std::exp(e));
      }
    }
    const double arg = fc < fe ? c : e;
    if (std::min(fc, fe) <= best_v) {
      d.nominal_inertia = std::exp(arg);
    } else {
      d.nominal_inertia = std::exp(l0 + (l1 - l0) * best / (n - 1));
    }
  }
  AnalysisOptions o{r.gamma_s, r.gamma_t};
  for (int i = 0; i <= 8; ++i) {
    const double jm = inertia(i);
    const LoopParams p = loop_for(r, d.g_design, d.nominal_inertia / jm, jm);
    d.worst_max_pole_modulus = std::max(d.worst_max_pole_modulus, max_modulus(outer_poles(p)));
    const InnerLoopResult in = analyze_inner(p, o);
    d.worst_s_peak = std::max(d.worst_s_peak, in.s_peak.value);
    d.worst_t_peak = std::max(d.worst_t_peak, in.t_peak.value);
    d.worst_x = std::max(d.worst_x, p.x());
    const OuterLoopResult out = analyze_outer(p);
    d.worst_so_peak = std::max(d.worst_so_peak, out.s_peak.value);
    auto lower = [](std::optional<double>& w, const std::optional<double>& v) {
      if (v && (!w || *v < *w)) w = v;
    };
    lower(d.worst_gain_margin, out.position.gain_margin);
    lower(d.worst_phase_margin_deg, out.position.phase_margin_deg);
    lower(d.worst_delay_margin_samples, out.input.delay_margin_samples);
  }
  {
    LoopParams p = loop_for(r, d.g_design, 1.0, r.inertia_lo);
    const PlantModel velocity = plant_model(p, false);
    const auto xs = inner_x_limit(p, velocity, true, 1.0 / r.gamma_s);
    const auto xt = inner_x_limit(p, velocity, false, 1.0 / r.gamma_t);
    if (xs && xt) d.x_max_loop = std::min(*xs, *xt);
  }
  if (!d.phase_lead) {
    d.warnings.push_back("no phase lead: C_i leads only for α > 1/(1+g·T_s), i.e. J_mn > J_hi/(1+g·T_s) = " +
                         write_number_text(d.phase_lead_min_inertia) + ", above the admissible J_mn ≤ " +
                         write_number_text(d.range_at_design->hi) +
                         " (Eq. 13/14 with the margin): C_i lags at the heavy end of the range — narrow the inertia range, "
                         "or lower --margin or Γ");
  }
  // Useless designs: a DOb slower than the outer loop it is supposed to serve.
  const double disc = r.kd * r.kd - 4.0 * r.kp;
  const double outer_bw = disc > 0 ? 0.5 * (r.kd + std::sqrt(disc)) : std::sqrt(r.kp);
  if (d.g_design < outer_bw) {
    d.warnings.push_back("g_DOb = " + write_number_text(d.g_design) + " rad/s is below the outer (PD) loop's bandwidth ≈ " +
                         write_number_text(outer_bw) + " rad/s: the DOb cannot reject disturbances in the loop's band — narrow the "
                         "inertia range, lower K_P/K_D or shorten the delay");
  }
  if (d.worst_s_peak > 1.0 / r.gamma_s * (1 + 1e-9) || d.worst_t_peak > 1.0 / r.gamma_t * (1 + 1e-9)) {
    d.warnings.push_back("with this loop (delay) the numerical ‖S_i‖∞/‖T_i‖∞ exceed 1/Γ over the inertia range: "
                         "the closed-form Eq. 13/14 limit does not hold here (use the numerical inner constraint)");
  }
  return d;
}

std::string yaml_snippet(const DesignResult& d) {
  if (!d.range_at_design) return "";
  const auto& r = d.request;
  std::ostringstream o;
  o << std::setprecision(8);
  o << "controller:\n"
    << "  nominal_inertia: " << d.nominal_inertia << "\n"
    << "  nominal_torque_constant: " << r.torque_constant << "\n"
    << "  dob: {bandwidth: " << d.g_design << ", variant: paper}\n"
    << "  pd: {kp: " << r.kp << ", kd: " << r.kd << ", derivative_on: error}\n";
  return o.str();
}

nlohmann::json to_json(const DesignResult& d) {
  using nlohmann::json;
  auto range = [](const std::optional<InertiaRange>& r) {
    return r ? json::array({r->lo, r->hi}) : json(nullptr);
  };
  const auto& r = d.request;
  return json{{"command", "design"},
              {"sample_time", r.sample_time},
              {"inertia_range", json::array({r.inertia_lo, r.inertia_hi})},
              {"torque_constant", r.torque_constant},
              {"gamma_s", r.gamma_s},
              {"gamma_t", r.gamma_t},
              {"kp", r.kp},
              {"kd", r.kd},
              {"delay_samples", r.delay_samples},
              {"viscous_friction", r.viscous},
              {"delay_source", r.delay_source.empty() ? json(nullptr) : json(r.delay_source)},
              {"design_margin", r.margin},
              {"phase_lead", {{"holds", d.phase_lead}, {"needs_nominal_inertia_above", d.phase_lead_min_inertia}}},
              {"max_bandwidth", r.max_bandwidth.value_or(1.0 / r.sample_time)},
              {"x_max", d.x_max},
              {"feasible", d.feasible},
              {"g_dob_max", d.feasible ? json(d.g_max) : json(nullptr)},
              {"limited_by_max_bandwidth", d.limited_by_cap},
              {"nominal_inertia_range_at_g_max", range(d.range_at_g_max)},
              {"g_dob", d.feasible ? json(d.g_design) : json(nullptr)},
              {"nominal_inertia_range", range(d.range_at_design)},
              {"nominal_inertia", d.range_at_design ? json(d.nominal_inertia) : json(nullptr)},
              {"margin",
               {{"range_ratio", d.range_ratio},
                {"worst_max_pole_modulus", d.worst_max_pole_modulus},
                {"worst_x", d.worst_x},
                {"worst_S_i_peak", d.worst_s_peak},
                {"worst_T_i_peak", d.worst_t_peak},
                {"S_i_margin", 1.0 - d.worst_s_peak * r.gamma_s},
                {"T_i_margin", 1.0 - d.worst_t_peak * r.gamma_t},
                {"S_i_limit", 1.0 / r.gamma_s},
                {"T_i_limit", 1.0 / r.gamma_t},
                {"worst_S_o_peak", d.worst_so_peak},
                {"worst_gain_margin", d.worst_gain_margin ? json(*d.worst_gain_margin) : json(nullptr)},
                {"worst_phase_margin_deg", d.worst_phase_margin_deg ? json(*d.worst_phase_margin_deg) : json(nullptr)},
                {"worst_delay_margin_samples",
                 d.worst_delay_margin_samples ? json(*d.worst_delay_margin_samples) : json(nullptr)},
                {"margin_breaks", "S_o, gain and phase margins: position; delay margin: plant input"}}},
              {"inner_constraint", r.numerical_inner ? "numerical (this loop, delay included)" : "closed form (Eq. 13/14)"},
              {"x_max_loop", d.x_max_loop ? json(*d.x_max_loop) : json(nullptr)},
              {"nominal_inertia_criterion", r.minimise_worst_sensitivity
                                                ? "smallest worst-case ||S_o|| (position break) over the inertia range"
                                                : "geometric mean of the admissible range"},
              {"warnings", d.warnings},
              {"yaml", yaml_snippet(d)}};
}

std::string human_report(const DesignResult& d) {
  const auto& r = d.request;
  std::ostringstream o;
  o << "doblab design: T_s = " << write_number_text(r.sample_time) << " s, J_m ∈ [" << write_number_text(r.inertia_lo) << ", "
    << write_number_text(r.inertia_hi) << "], K_τ = K_τn = " << write_number_text(r.torque_constant) << ", K_P = " << write_number_text(r.kp)
    << ", K_D = " << write_number_text(r.kd) << ", loop delay " << write_number_text(r.delay_samples) << " samples";
  if (!r.delay_source.empty()) o << " (" << r.delay_source << ")";
  if (r.viscous != 0.0) o << ", viscous friction b = " << write_number_text(r.viscous) << " N·m·s/rad (in G_P, b/J_m per inertia)";
  o << "\n";
  if (r.numerical_inner) {
    o << "  Eq. 13/14 with Γ_S = " << write_number_text(r.gamma_s) << ", Γ_T = " << write_number_text(r.gamma_t)
      << ": this loop's numerical ‖S_i‖∞, ‖T_i‖∞ (delay included) for the largest α = J_mn/J_lo"
      << " (the no-delay closed form would allow x ≤ " << write_number_text(d.x_max) << ")\n";
  } else {
    o << "  Eq. 13/14 with Γ_S = " << write_number_text(r.gamma_s) << ", Γ_T = " << write_number_text(r.gamma_t) << ": x = α·g·T_s ≤ "
      << write_number_text(d.x_max) << " for the largest α = J_mn/J_lo (closed form)\n";
  }
  o << "  every limit kept with a margin of " << write_number_text(100.0 * r.margin)
    << " % (x ≤ (1 − m)·x_max, α inside [(1 + m)·α_lo, (1 − m)·α_hi]; --margin)\n";
  if (!d.feasible) {
    o << "  INFEASIBLE: no g_DOb ≤ " << write_number_text(r.max_bandwidth.value_or(1.0 / r.sample_time))
      << " rad/s keeps the outer loop stable over the whole inertia range under Eq. 13/14\n"
      << "  (narrow the inertia range, change K_P/K_D, or relax Γ_S/Γ_T)\n";
    return o.str();
  }
  o << "  largest g_DOb = " << write_number_text(d.g_max) << " rad/s"
    << (d.limited_by_cap ? " (limited by the bandwidth cap, --max-bandwidth, default 1/T_s)" : " (where the admissible J_mn range closes)") << "\n";
  if (d.range_at_g_max) {
    o << "    admissible J_mn there: [" << write_number_text(d.range_at_g_max->lo) << ", " << write_number_text(d.range_at_g_max->hi) << "]\n";
  }
  if (d.range_at_design) {
    o << "  design g_DOb = " << write_number_text(d.g_design) << " rad/s (" << write_number_text(r.bandwidth_margin) << "·max)\n";
    o << "    admissible J_mn: [" << write_number_text(d.range_at_design->lo) << ", " << write_number_text(d.range_at_design->hi)
      << "] (ratio " << write_number_text(d.range_ratio) << ")\n";
    o << "    recommended J_mn = " << write_number_text(d.nominal_inertia)
      << (r.minimise_worst_sensitivity ? " (smallest worst-case ‖S_o‖∞ over the inertia range)" : " (geometric mean)")
      << (d.phase_lead ? ", C_i phase lead at every J_m (J_mn > J_hi/(1+gT_s) = " + write_number_text(d.phase_lead_min_inertia) + ")"
                       : ", NO phase lead (see the warning)")
      << "\n";
    o << "  inner constraint: "
      << (r.numerical_inner ? "numerical Eq. 13/14 of this loop (delay included)" : "closed-form Eq. 13/14 x ≤ x_max");
    if (d.x_max_loop) o << "; this loop's limit at the design g: x ≤ " << write_number_text(*d.x_max_loop);
    o << "\n";
    o << "  margin left over J_m ∈ [" << write_number_text(r.inertia_lo) << ", " << write_number_text(r.inertia_hi) << "]:\n";
    o << "    worst max |pole| = " << write_number_text(d.worst_max_pole_modulus) << " (< 1)\n";
    o << "    worst x = " << write_number_text(d.worst_x) << " (≤ " << write_number_text(d.x_max) << ")\n";
    o << "    worst ‖S_i‖∞ = " << write_number_text(d.worst_s_peak) << " (≤ 1/Γ_S = " << write_number_text(1.0 / r.gamma_s)
      << ", " << write_number_text(100.0 * (1.0 - d.worst_s_peak * r.gamma_s)) << " % below), worst ‖T_i‖∞ = "
      << write_number_text(d.worst_t_peak) << " (≤ 1/Γ_T = " << write_number_text(1.0 / r.gamma_t) << ", "
      << write_number_text(100.0 * (1.0 - d.worst_t_peak * r.gamma_t)) << " % below)\n";
    o << "    outer loop: worst ‖S_o‖∞ = " << write_number_text(d.worst_so_peak) << ", smallest gain margin "
      << (d.worst_gain_margin ? write_number_text(*d.worst_gain_margin) : std::string("∞")) << ", phase margin "
      << (d.worst_phase_margin_deg ? write_number_text(*d.worst_phase_margin_deg) + "°" : std::string("n/a"))
      << " (position break), delay margin "
      << (d.worst_delay_margin_samples ? write_number_text(*d.worst_delay_margin_samples) : std::string("∞"))
      << " samples (plant-input break)\n";
    for (const auto& w : d.warnings) o << "  WARNING: " << w << "\n";
    o << "  scenario snippet (K_tau_n = K_tau):\n";
    std::istringstream lines(yaml_snippet(d));
    for (std::string line; std::getline(lines, line);) o << "    " << line << "\n";
  }
  return o.str();
}

}  // namespace doblab::analysis
