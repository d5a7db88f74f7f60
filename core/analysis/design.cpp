#include "core/analysis/design.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/closed_forms.hpp"

namespace doblab::analysis {

namespace {

LoopParams loop_for(const DesignRequest& r, double g, double alpha) {
  LoopParams p;
  p.sample_time = r.sample_time;
  p.alpha = alpha;
  p.dob_bandwidth = g;
  p.kp = r.kp;
  p.kd = r.kd;
  p.delay_samples = r.delay_samples;
  return p;
}

double x_max_of(const DesignRequest& r) {
  return std::min(closed_form::eq13_x_max(r.gamma_s), closed_form::eq14_x_max(r.gamma_t));
}

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(6) << v;
  return o.str();
}

}  // namespace

std::optional<InertiaRange> admissible_nominal_inertia(const DesignRequest& r, double g) {
  const double alpha_cap = x_max_of(r) / (g * r.sample_time);  // Eq. 13/14 at the largest α
  LoopParams p = loop_for(r, g, 1.0);
  const PlantModel plant = plant_model(p, true);
  IntervalScan scan;
  scan.min = 1e-7 * alpha_cap;
  scan.max = 1.25 * alpha_cap;
  scan.points_per_decade = 20;
  const auto intervals = stable_intervals(
      [&](double a) {
        LoopParams q = p;
        q.alpha = a;
        return outer_stable(q, plant);
      },
      scan);
  std::optional<InertiaRange> best;
  for (const auto& i : intervals) {
    const double hi_alpha = std::min(i.hi.value_or(alpha_cap), alpha_cap);
    InertiaRange range{r.inertia_hi * i.lo, r.inertia_lo * hi_alpha};
    // The open end at the scan floor (lo = 0) still needs a positive J_mn.
    if (i.lo == 0.0) range.lo = r.inertia_hi * scan.min;
    if (range.hi > range.lo && (!best || range.hi / range.lo > best->hi / best->lo)) best = range;
  }
  return best;
}

DesignResult design(const DesignRequest& r) {
  if (!(r.sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
  if (!(r.inertia_lo > 0 && r.inertia_hi >= r.inertia_lo)) throw std::invalid_argument("need 0 < LO <= HI");
  if (!(r.gamma_s > 0 && r.gamma_s < 1) || !(r.gamma_t > 0 && r.gamma_t < 1))
    throw std::invalid_argument("gamma must be in (0, 1)");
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
  d.nominal_inertia = std::sqrt(d.range_at_design->lo * d.range_at_design->hi);
  d.range_ratio = d.range_at_design->hi / d.range_at_design->lo;
  AnalysisOptions o{r.gamma_s, r.gamma_t};
  for (int i = 0; i <= 8; ++i) {
    const double jm = r.inertia_lo * std::pow(r.inertia_hi / r.inertia_lo, i / 8.0);
    const LoopParams p = loop_for(r, d.g_design, d.nominal_inertia / jm);
    d.worst_max_pole_modulus = std::max(d.worst_max_pole_modulus, max_modulus(outer_poles(p)));
    const InnerLoopResult in = analyze_inner(p, o);
    d.worst_s_peak = std::max(d.worst_s_peak, in.s_peak.value);
    d.worst_t_peak = std::max(d.worst_t_peak, in.t_peak.value);
    d.worst_x = std::max(d.worst_x, p.x());
  }
  return d;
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
                {"S_i_limit", 1.0 / r.gamma_s},
                {"T_i_limit", 1.0 / r.gamma_t}}}};
}

std::string human_report(const DesignResult& d) {
  const auto& r = d.request;
  std::ostringstream o;
  o << "doblab design: T_s = " << fmt(r.sample_time) << " s, J_m ∈ [" << fmt(r.inertia_lo) << ", "
    << fmt(r.inertia_hi) << "], K_τ = K_τn = " << fmt(r.torque_constant) << ", K_P = " << fmt(r.kp)
    << ", K_D = " << fmt(r.kd) << ", loop delay " << fmt(r.delay_samples) << " samples\n";
  o << "  Eq. 13/14 with Γ_S = " << fmt(r.gamma_s) << ", Γ_T = " << fmt(r.gamma_t) << ": x = α·g·T_s ≤ "
    << fmt(d.x_max) << " for the largest α = J_mn/J_lo\n";
  if (!d.feasible) {
    o << "  INFEASIBLE: no g_DOb ≤ " << fmt(r.max_bandwidth.value_or(1.0 / r.sample_time))
      << " rad/s keeps the outer loop stable over the whole inertia range under Eq. 13/14\n"
      << "  (narrow the inertia range, change K_P/K_D, or relax Γ_S/Γ_T)\n";
    return o.str();
  }
  o << "  largest g_DOb = " << fmt(d.g_max) << " rad/s"
    << (d.limited_by_cap ? " (limited by --max-bandwidth)" : " (where the admissible J_mn range closes)") << "\n";
  if (d.range_at_g_max) {
    o << "    admissible J_mn there: [" << fmt(d.range_at_g_max->lo) << ", " << fmt(d.range_at_g_max->hi) << "]\n";
  }
  if (d.range_at_design) {
    o << "  design g_DOb = " << fmt(d.g_design) << " rad/s (" << fmt(r.bandwidth_margin) << "·max)\n";
    o << "    admissible J_mn: [" << fmt(d.range_at_design->lo) << ", " << fmt(d.range_at_design->hi)
      << "] (ratio " << fmt(d.range_ratio) << ")\n";
    o << "    recommended J_mn = " << fmt(d.nominal_inertia) << " (geometric mean)\n";
    o << "  margin left over J_m ∈ [" << fmt(r.inertia_lo) << ", " << fmt(r.inertia_hi) << "]:\n";
    o << "    worst max |pole| = " << fmt(d.worst_max_pole_modulus) << " (< 1)\n";
    o << "    worst x = " << fmt(d.worst_x) << " (≤ " << fmt(d.x_max) << ")\n";
    o << "    worst ‖S_i‖∞ = " << fmt(d.worst_s_peak) << " (≤ " << fmt(1.0 / r.gamma_s) << "), worst ‖T_i‖∞ = "
      << fmt(d.worst_t_peak) << " (≤ " << fmt(1.0 / r.gamma_t) << ")\n";
  }
  return o.str();
}

}  // namespace doblab::analysis
