// doblab design [CONFIG] [--sample-time TS] [--inertia-range LO HI] [options]
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/analysis/design.hpp"
#include "core/analysis/workspace.hpp"
#include "core/scenario/config.hpp"
#include "core/study/measured_latency.hpp"

namespace doblab::cli {

static const char* kDesignHelp =
    "usage: doblab design [CONFIG [--set key=value]...] [--sample-time TS] [--inertia-range LO HI]\n"
    "                     [--torque-constant K] [--gamma-s G] [--gamma-t G] [--kp KP --kd KD]\n"
    "                     [--delay SAMPLES | --latency-from RUN_DIR] [--viscous B] [--margin M]\n"
    "                     [--max-bandwidth G] [--bandwidth-margin M]\n"
    "                     [--inner numerical|closed-form] [--criterion worst-sensitivity|geometric-mean]\n"
    "                     [--joint I] [--json]\n"
    "\n"
    "Largest DOb bandwidth g_DOb and the range of nominal inertia J_mn that meet Eq. 13/14\n"
    "(paper DOb) and keep the discrete outer loop stable for every true inertia J_m in\n"
    "[LO, HI] (robust over the uncertainty), with the margin left (docs/analysis.md).\n"
    "With CONFIG, T_s, K_tau, K_P, K_D, the loop delay and the inertia (range [J_m, J_m]) come\n"
    "from the scenario; the flags override them. The report ends with a YAML snippet.\n"
    "\n"
    "  --inner MODE          Eq. 13/14 as this loop's numerical limit (default when the delay\n"
    "                        is not 0) or the no-delay closed form x <= x_max\n"
    "  --criterion C         J_mn in the admissible range: smallest worst-case ||S_o|| over the\n"
    "                        inertia range (worst-sensitivity, default) or its geometric mean\n"
    "  --sample-time TS      T_s in s (required, > 0)\n"
    "  --inertia-range LO HI true inertia range in kg·m² (required, 0 < LO <= HI)\n"
    "  --torque-constant K   K_tau = K_tau_n in N·m/A (default 1; alpha = J_mn/J_m)\n"
    "  --gamma-s G           Gamma_S of Eq. 13, 0 < G < 1 (default 0.5)\n"
    "  --gamma-t G           Gamma_T of Eq. 14, 0 < G < 1 (default 0.5)\n"
    "  --kp KP --kd KD       PD gains, both or neither (default 1000 and 25, paper Fig. 6)\n"
    "  --delay SAMPLES       total loop delay in samples, fractions exact, 0..50 (default 0)\n"
    "  --viscous B           viscous friction b in N·m·s/rad, in G_P (default 0; CONFIG gives its own)\n"
    "  --latency-from RUN_DIR  design for the loop delay that run measured (its mean; replaces\n"
    "                        --delay and the CONFIG's)\n"
    "  --margin M            relative margin kept off Eq. 13/14 and the stability boundaries,\n"
    "                        0 <= M < 0.5 (default 0.1)\n"
    "  --max-bandwidth G     upper end of the g_DOb search in rad/s (default 1/T_s: beyond it\n"
    "                        the backward-Euler Q(z) no longer behaves as a g_DOb low-pass;\n"
    "                        at most 100/T_s)\n"
    "  --bandwidth-margin M  design g_DOb = M·(largest g_DOb), 0 < M <= 1 (default 0.8)\n"
    "  --joint I             CONFIG with robot: (docs/design.md §12): design for joint I, its\n"
    "                        true inertia range M_ii,min..M_ii,max over the workspace and the\n"
    "                        payload phases (as doblab analyze reports it)\n"
    "  --json                print JSON instead of the report\n";

namespace {

double positive(const std::string& flag, const std::string& text) {
  const double v = parse_double(flag, text);
  if (!(v > 0.0)) throw UsageError(flag + " must be > 0, got " + text);
  return v;
}

// --joint I (removed from `rest`): a robot's joint to design for.
std::optional<std::size_t> take_joint(std::vector<std::string>& rest) {
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] != "--joint") continue;
    if (i + 1 >= rest.size()) throw UsageError("--joint needs a joint index");
    const std::size_t joint = joint_option("--joint", rest[i + 1]);
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i), rest.begin() + static_cast<std::ptrdiff_t>(i) + 2);
    return joint;
  }
  return std::nullopt;
}

double unit_open(const std::string& flag, const std::string& text) {
  const double v = parse_double(flag, text);
  if (!(v > 0.0 && v < 1.0)) throw UsageError(flag + " must be in (0, 1), got " + text);
  return v;
}

}  // namespace

int cmd_design(const Args& args) {
  analysis::DesignRequest r;
  bool have_ts = false;
  bool have_range = false;
  bool have_kp = false;
  bool have_kd = false;
  bool json = false;
  std::optional<std::string> inner_mode;
  std::optional<std::string> latency_from;
  std::string criterion = "worst-sensitivity";
  // CONFIG (positional) and --set first: the scenario gives the defaults, the flags override.
  std::optional<std::string> config;
  std::vector<std::string> overrides;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--set") {
      if (i + 1 >= args.size()) throw UsageError("--set needs a value");
      overrides.push_back(args[++i]);
    } else if (!config && i == 0 && !args[i].empty() && args[i][0] != '-') {
      config = args[i];
    } else {
      rest.push_back(args[i]);
    }
  }
  if (!overrides.empty() && !config) throw UsageError("--set needs a CONFIG");
  const std::optional<std::size_t> joint = take_joint(rest);
  if (joint && !config) throw UsageError("--joint needs a CONFIG with robot:");
  if (config) {
    const Scenario loaded = load_scenario(*config, overrides);
    if (loaded.robot && !joint) {
      throw UsageError(loaded.source_file + " has robot: (" + std::to_string(loaded.axes.size()) +
                       " axes): name the joint to design for, --joint I (its inertia range over the workspace)");
    }
    if (joint && (!loaded.robot || *joint >= loaded.axes.size())) {
      throw UsageError("--joint " + std::to_string(*joint) + ": " + loaded.source_file +
                       (loaded.robot ? " has axes 0.." + std::to_string(loaded.axes.size() - 1) : " has no robot:"));
    }
    // A robot's joint: its decoupled loop over M_ii's range on the workspace (core/analysis/workspace.hpp).
    const std::optional<analysis::JointRange> range = joint ? std::optional(analysis::joint_range(loaded, *joint)) : std::nullopt;
    const Scenario s = joint ? analysis::decoupled_joint(loaded, *joint, range->inertia_initial) : loaded;
    r.sample_time = s.sample_time;
    r.inertia_lo = range ? range->inertia_min : s.plant.inertia;
    r.inertia_hi = range ? range->inertia_max : s.plant.inertia;
    r.torque_constant = s.plant.torque_constant;
    r.kp = s.controller.kp;
    r.kd = s.controller.kd;
    r.delay_samples = s.network.state_delay.nominal_samples() + s.network.command_delay.nominal_samples();
    r.viscous = s.plant.disturbance.friction.viscous;
    r.source = s.source_file;
    have_ts = have_range = have_kp = have_kd = true;
    if (s.controller.dob_variant != DobVariant::paper || s.plant.sensor.velocity_bandwidth ||
        s.controller.derivative_on != DerivativeOn::error)
      std::cerr << "doblab design: note: the design assumes the paper DOb, derivative on error and ideal velocity; "
                   "the scenario's variant/filter are not part of it (check the result with analyze)\n";
  }
  const Args& args_ = rest;
  for (std::size_t i = 0; i < args_.size(); ++i) {
    const auto& args = args_;
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kDesignHelp;
      return 0;
    } else if (a == "--sample-time") {
      r.sample_time = positive(a, value());
      have_ts = true;
    } else if (a == "--inertia-range") {
      r.inertia_lo = positive(a, value());
      r.inertia_hi = positive(a, value());
      have_range = true;
    } else if (a == "--torque-constant") {
      r.torque_constant = positive(a, value());
    } else if (a == "--gamma-s") {
      r.gamma_s = unit_open(a, value());
    } else if (a == "--gamma-t") {
      r.gamma_t = unit_open(a, value());
    } else if (a == "--kp") {
      r.kp = positive(a, value());
      have_kp = true;
    } else if (a == "--kd") {
      r.kd = positive(a, value());
      have_kd = true;
    } else if (a == "--delay") {
      r.delay_samples = parse_double(a, value());
      if (!(r.delay_samples >= 0.0 && r.delay_samples <= analysis::kMaxDesignDelaySamples))
        throw UsageError("--delay must be in [0, " + std::to_string(int(analysis::kMaxDesignDelaySamples)) +
                         "] samples, got " + args[i]);
    } else if (a == "--margin") {
      r.margin = parse_double(a, value());
      if (!(r.margin >= 0.0 && r.margin < 0.5)) throw UsageError("--margin must be in [0, 0.5), got " + args[i]);
    } else if (a == "--latency-from") {
      latency_from = value();
    } else if (a == "--viscous") {
      r.viscous = parse_double(a, value());
      if (!(r.viscous >= 0.0 && r.viscous < 1e12)) throw UsageError("--viscous must be in [0, 1e12) N·m·s/rad");
    } else if (a == "--max-bandwidth") {
      r.max_bandwidth = positive(a, value());
    } else if (a == "--bandwidth-margin") {
      r.bandwidth_margin = parse_double(a, value());
      if (!(r.bandwidth_margin > 0.0 && r.bandwidth_margin <= 1.0))
        throw UsageError("--bandwidth-margin must be in (0, 1]");
    } else if (a == "--json") {
      json = true;
    } else if (a == "--inner") {
      inner_mode = value();
      if (*inner_mode != "numerical" && *inner_mode != "closed-form")
        throw UsageError("--inner must be numerical or closed-form, got '" + *inner_mode + "'");
    } else if (a == "--criterion") {
      criterion = value();
      if (criterion != "worst-sensitivity" && criterion != "geometric-mean")
        throw UsageError("--criterion must be worst-sensitivity or geometric-mean, got '" + criterion + "'");
    } else {
      throw UsageError("unknown argument '" + a + "'");
    }
  }
  if (!have_ts) throw UsageError("--sample-time TS is required");
  if (!have_range) throw UsageError("--inertia-range LO HI is required");
  if (r.inertia_lo > r.inertia_hi) throw UsageError("--inertia-range: LO must be <= HI");
  if (have_kp != have_kd) throw UsageError("--kp and --kd go together");
  // The search runs over g·T_s ∈ [1e-6, cap·T_s]; beyond 100/T_s the Q(z) is no low-pass at all.
  if (r.max_bandwidth && *r.max_bandwidth * r.sample_time > analysis::kMaxDesignBandwidthTs)
    throw UsageError("--max-bandwidth must be <= " + std::to_string(int(analysis::kMaxDesignBandwidthTs)) +
                     "/T_s = " + std::to_string(analysis::kMaxDesignBandwidthTs / r.sample_time) + " rad/s");
  if (r.sample_time > 10.0) throw UsageError("--sample-time must be <= 10 s");
  for (double v : {r.inertia_lo, r.inertia_hi, r.kp, r.kd, r.torque_constant})
    if (!(v < 1e12)) throw UsageError("--inertia-range, --kp, --kd and --torque-constant must be < 1e12");
  if (r.inertia_hi / r.inertia_lo > 1e6) throw UsageError("--inertia-range: HI/LO must be <= 1e6");
  if (config && (r.delay_samples < 0.0 || r.delay_samples > analysis::kMaxDesignDelaySamples))
    throw UsageError("the scenario's loop delay " + std::to_string(r.delay_samples) + " samples is outside [0, 50] for design");
  if (latency_from) {
    // The loop delay a recorded run really had (core/study/measured_latency.hpp): its mean.
    analysis::MeasuredLatency m;
    try {
      m = analysis::measured_latency(*latency_from);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--latency-from: ") + e.what());
    }
    r.delay_samples = analysis::in_samples_of(m, m.mean, r.sample_time);
    char b[200];
    std::snprintf(b, sizeof b, "mean of %s's %s latency; p50 %.4g, p99 %.4g samples", latency_from->c_str(),
                  m.mode.c_str(), analysis::in_samples_of(m, m.p50, r.sample_time),
                  analysis::in_samples_of(m, m.p99, r.sample_time));
    r.delay_source = b;
    if (r.delay_samples > analysis::kMaxDesignDelaySamples)
      throw UsageError("--latency-from: the measured loop delay " + std::to_string(r.delay_samples) +
                       " samples is outside [0, 50] for design");
  }
  r.numerical_inner = inner_mode ? *inner_mode == "numerical" : r.delay_samples > 0.0;
  r.minimise_worst_sensitivity = criterion == "worst-sensitivity";
  const analysis::DesignResult d = analysis::design(r);
  if (json) {
    std::cout << analysis::to_json(d).dump(2) << "\n";
  } else {
    std::cout << analysis::human_report(d);
  }
  return 0;
}

}  // namespace doblab::cli
