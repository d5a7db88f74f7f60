#include "core/scenario/config.hpp"
#include "core/scenario/config_reader.hpp"
#include "core/scenario/fault_config.hpp"
#include "core/scenario/robot_config.hpp"
#include "core/scenario/expectation_config.hpp"

#include <yaml-cpp/yaml.h>

#include "core/model/disturbance.hpp"
#include "core/base/edit_distance.hpp"
#include "core/base/install_layout.hpp"
#include "core/base/number_text.hpp"
#include "core/base/regular_file.hpp"
#include "core/base/utf8.hpp"
#include "core/scenario/yaml_structure.hpp"

#include <cmath>
#include <filesystem>
#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace doblab {
namespace {
using namespace config;


const Options<TimingMode> kModes{{"lockstep", TimingMode::lockstep}, {"realtime", TimingMode::realtime}};
const Options<DobVariant> kVariants{
    {"paper", DobVariant::paper}, {"time_aligned", DobVariant::time_aligned}, {"off", DobVariant::off}};
const Options<DerivativeOn> kDerivative{{"error", DerivativeOn::error}, {"measurement", DerivativeOn::measurement}};
const Options<VelocityFilter> kFilters{{"digital", VelocityFilter::digital}, {"analog", VelocityFilter::analog}};
const Options<ReferenceType> kReferences{{"step", ReferenceType::step},
                                         {"smooth_step", ReferenceType::smooth_step},
                                         {"sine", ReferenceType::sine},
                                         {"chirp", ReferenceType::chirp},
                                         {"min_jerk", ReferenceType::min_jerk}};
const Options<LossModel> kLoss{{"bernoulli", LossModel::bernoulli}, {"gilbert_elliott", LossModel::gilbert_elliott}};
const Options<LockstepQos> kLockstepQos{{"best_effort", LockstepQos::best_effort}, {"reliable", LockstepQos::reliable}};
const Options<LatePolicy> kLate{{"apply_late", LatePolicy::apply_late}, {"hold_previous", LatePolicy::hold_previous}};

// The ranges (README "Configuration reference"): every accepted value keeps the simulation
// bounded in time and memory. Dimensionless products with T_s are what the discrete loop sees.
using config::kPhysMax;
using config::kPhysMin;
using config::kTimeMax;
constexpr double kPhysicalBound = 1e9;  // torques, currents, positions, velocities
constexpr double kFreqMax = 1e7;                    // Hz
constexpr double kMaxFrictionStiffness = 10.0;      // F_c·T_s/(J_m·v_s)
constexpr double kMaxRk4Rate = 2.0;                 // (b/J_m or g_v)·T_s/substeps; RK4 is stable to 2.78
constexpr double kMaxGainProduct = 1e6;             // g_DOb·T_s, kp·T_s², kd·T_s
constexpr double kAlphaMin = 1e-6, kAlphaMax = 1e6;
constexpr int kMaxSubsteps = 32;
constexpr std::size_t kMaxLoadSteps = 1000;

constexpr std::int64_t kMaxMultisinePeriod = 10'000'000;  // samples per multisine period
constexpr std::size_t kMaxMultisineTones = 500;

// plant.disturbance.multisine (scenario.hpp: MultisineLoad). The period 1/f_0 must be a whole
// number of samples N so that every tone falls on a DFT bin of whole periods (analyze --measured).
void read_multisine(MapReader m, double ts, MultisineLoad& ms) {
  ms = MultisineLoad{};
  ms.sample_time = ts;
  ms.amplitude = m.number("amplitude", 0.0, 0.0, kPhysicalBound);
  ms.start = m.number("start", 0.0, 0.0, kTimeMax);
  ms.schroeder = m.choice("phases", std::optional(true), Options<bool>{{"schroeder", true}, {"zero", false}});
  const bool active = ms.amplitude != 0.0;
  const std::optional<double> f0 = active ? std::optional(m.number("base_frequency", std::nullopt, 0.0, 0.5 / ts, true,
                                                                   false, "at most the Nyquist frequency 1/(2*sample_time)"))
                                          : m.optional_number("base_frequency", 0.0, 0.5 / ts, true, false);
  if (f0) {
    const double n = 1.0 / (*f0 * ts);
    const double whole = std::round(n);
    if (std::abs(n - whole) > 1e-6 * whole || whole < 2.0 || whole > static_cast<double>(kMaxMultisinePeriod)) {
      m.fail("base_frequency", "1/(base_frequency*sample_time) a whole number of samples in [2, 1e7]",
             "the period is " + fmt(n) + " samples; every tone must fall on a DFT bin of whole periods");
    }
    ms.period_samples = static_cast<std::int64_t>(whole);
    ms.base_frequency = *f0;
  }
  const std::int64_t nyquist = ms.period_samples / 2;
  const bool has_list = m.has_non_null("harmonics");
  const bool has_tones = m.has_non_null("tones");
  if (has_list && has_tones) m.fail("tones", "either harmonics or tones, not both");
  if (active && !has_list && !has_tones) m.missing("harmonics", "a list of integers m (tone at m*base_frequency), or tones: K");
  if ((has_list || has_tones) && !f0) m.missing("base_frequency", "a number > 0 (the multisine's fundamental, Hz)");
  if (has_list) {
    YAML::Node list = m.raw("harmonics");
    const std::string path = m.key_path("harmonics");
    const std::string expected = "a list of at most " + std::to_string(kMaxMultisineTones) +
                                 " distinct integers in [1, " + std::to_string(nyquist) + "] (1/(2*base_frequency*sample_time))";
    if (!list.IsSequence() || list.size() == 0 || list.size() > kMaxMultisineTones) m.fail("harmonics", expected);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = path + "[" + std::to_string(i) + "]";
      const auto v = is_plain(list[i]) ? parse_integer_text(list[i].Scalar()) : std::nullopt;
      if (!v || *v < 1 || *v > nyquist) {
        throw ConfigError(m.source().where(item, list[i]) + ": " + item + ": expected an integer in [1, " +
                          std::to_string(nyquist) + "], got " + show(list[i]));
      }
      ms.harmonics.push_back(static_cast<int>(*v));
    }
    std::sort(ms.harmonics.begin(), ms.harmonics.end());
    if (std::adjacent_find(ms.harmonics.begin(), ms.harmonics.end()) != ms.harmonics.end()) {
      m.fail("harmonics", expected, "a harmonic is listed twice");
    }
  } else if (has_tones) {
    // K log-spaced distinct harmonics from 1 to N/2 (the Nyquist tone included).
    const auto k_max = static_cast<std::int64_t>(std::min<std::size_t>(kMaxMultisineTones, static_cast<std::size_t>(nyquist)));
    const auto k = m.integer("tones", std::nullopt, 1, std::max<std::int64_t>(1, k_max));
    ms.harmonics = log_spaced_harmonics(static_cast<int>(k), nyquist);
  }
  ms.phases = multisine_phases(ms.harmonics, ms.period_samples, ms.schroeder);
  m.finish();
}

void read_plant(MapReader m, double ts, PlantParams& p) {
  p.inertia = m.number("inertia", std::nullopt, kPhysMin, kPhysMax);
  p.torque_constant = m.number("torque_constant", std::nullopt, kPhysMin, kPhysMax);
  p.current_limit = m.optional_number("current_limit", 0.0, kPhysicalBound, true, false);
  {
    MapReader init = m.child("initial");
    p.initial_position = init.number("position", 0.0, -kPhysicalBound, kPhysicalBound);
    p.initial_velocity = init.number("velocity", 0.0, -kPhysicalBound, kPhysicalBound);
    init.finish();
  }
  // substeps first: the RK4 bounds below depend on it.
  p.substeps = static_cast<int>(m.integer("substeps", 8, 1, kMaxSubsteps));
  {
    MapReader d = m.child("disturbance");
    p.disturbance.load_steps.clear();
    if (d.has_non_null("load_steps")) {
      YAML::Node list = d.raw("load_steps");
      if (!list.IsSequence()) d.fail("load_steps", "a list of {time, torque}");
      if (list.size() > kMaxLoadSteps) {
        d.fail("load_steps", "a list of at most " + std::to_string(kMaxLoadSteps) + " {time, torque}");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string item = d.key_path("load_steps") + "[" + std::to_string(i) + "]";
        if (!list[i].IsMap()) {
          throw ConfigError(m.source().where(item, list[i]) + ": " + item + ": expected {time, torque}, got " +
                            show(list[i]));
        }
        MapReader s(list[i], item, m.source());
        LoadStep step;
        step.time = s.number("time", std::nullopt, 0.0, kTimeMax);
        step.torque = s.number("torque", std::nullopt, -kPhysicalBound, kPhysicalBound);
        s.finish();
        p.disturbance.load_steps.push_back(step);
      }
    }
    MapReader sine = d.child("sine");
    p.disturbance.sine.amplitude = sine.number("amplitude", 0.0, -kPhysicalBound, kPhysicalBound);
    p.disturbance.sine.frequency = sine.number("frequency", 0.0, 0.0, kFreqMax);
    sine.finish();
    read_multisine(d.child("multisine"), ts, p.disturbance.multisine);
    MapReader f = d.child("friction");
    auto& fr = p.disturbance.friction;
    fr.coulomb = f.number("coulomb", 0.0, 0.0, kPhysMax);
    // The tanh(q̇/v_s) slope F_c/v_s sets the RK4 step h_stiff = 0.1·v_s·J_m/F_c: bounding
    // F_c·T_s/(J_m·v_s) ≤ 10 bounds the sub-steps at 100 per sample.
    const double vs_min = std::max(kPhysMin, fr.coulomb * ts / (kMaxFrictionStiffness * p.inertia));
    fr.coulomb_velocity = f.number("coulomb_velocity", 0.01, vs_min, kPhysMax, false, false,
                                   vs_min > kPhysMin ? "coulomb*sample_time/(inertia*coulomb_velocity) <= 10 "
                                                       "bounds the RK4 sub-steps per sample"
                                                     : "");
    const double b_max = kMaxRk4Rate * p.substeps * p.inertia / ts;
    fr.viscous = f.number("viscous", 0.0, 0.0, std::min(kPhysMax, b_max), false, false,
                          b_max < kPhysMax ? "viscous*sample_time/(inertia*substeps) <= 2 keeps the RK4 sub-step stable"
                                           : "");
    f.finish();
    d.finish();
  }
  {
    MapReader s = m.child("sensor");
    p.sensor.velocity_filter = s.choice("velocity_filter", std::optional(VelocityFilter::digital), kFilters);
    if (p.sensor.velocity_filter == VelocityFilter::analog) {
      // the analog filter is a plant state integrated by the same RK4 sub-steps
      p.sensor.velocity_bandwidth =
          s.optional_number("velocity_bandwidth", 0.0, kMaxRk4Rate * p.substeps / ts, true, false,
                            "velocity_bandwidth*sample_time/substeps <= 2 keeps the RK4 sub-step stable");
    } else {
      p.sensor.velocity_bandwidth = s.optional_number("velocity_bandwidth", 0.0, kMaxGainProduct / ts, true, false,
                                                      "velocity_bandwidth*sample_time <= 1e6");
    }
    p.sensor.velocity_noise_std = s.number("velocity_noise_std", 0.0, 0.0, kPhysicalBound);
    p.sensor.encoder_counts = s.optional_integer("encoder_counts", 1, std::int64_t{1} << 40);
    p.sensor.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    {
      // The paper's z^−d·L_o (position_delay.hpp): only the position to the PD is old.
      MapReader pd = s.child("position_delay");
      p.sensor.position_delay.samples = static_cast<int>(pd.integer("samples", 0, 0, kMaxPositionDelaySamples));
      p.sensor.position_delay.fraction = pd.number("fraction", 0.0, 0.0, 1.0, false, true);
      pd.finish();
    }
    s.finish();
  }
  p.watchdog_samples = static_cast<int>(m.integer("watchdog_samples", 20, 1, 1000000));
  m.finish();
}

constexpr std::size_t kMaxWaypoints = 1000;

// min_jerk: {waypoints: [{t, position}, ...]}, 1 to kMaxWaypoints, times strictly increasing.
void read_waypoints(MapReader& r, ReferenceParams& ref) {
  const YAML::Node list = r.raw("waypoints");
  if (!r.has("waypoints")) r.missing("waypoints", "a list of {t, position}");
  const std::string expected = "a list of 1 to " + std::to_string(kMaxWaypoints) + " {t, position}";
  if (!list.IsSequence() || list.size() == 0 || list.size() > kMaxWaypoints) r.fail("waypoints", expected);
  for (std::size_t i = 0; i < list.size(); ++i) {
    MapReader w(list[i], r.key_path("waypoints[" + std::to_string(i) + "]"), r.source());
    const double lo = ref.waypoints.empty() ? 0.0 : ref.waypoints.back().time;
    const double t = w.number("t", std::nullopt, lo, kTimeMax, !ref.waypoints.empty(), false,
                              ref.waypoints.empty() ? "" : "after the previous waypoint's t");
    ref.waypoints.push_back({t, w.number("position", std::nullopt, -kPhysicalBound, kPhysicalBound)});
    w.finish();
  }
}

void read_reference(MapReader r, ReferenceParams& ref) {
  ref.type = r.choice("type", std::optional(ReferenceType::step), kReferences);
  if (ref.type == ReferenceType::min_jerk) {
    read_waypoints(r, ref);
    r.finish();
    return;
  }
  ref.amplitude = r.number("amplitude", 1.0, -kPhysicalBound, kPhysicalBound);
  switch (ref.type) {
    case ReferenceType::step:
      ref.time = r.number("time", 0.0, 0.0, kTimeMax);
      break;
    case ReferenceType::smooth_step:
      ref.time = r.number("time", 0.0, 0.0, kTimeMax);
      ref.duration = r.number("duration", 0.1, 0.0, kTimeMax, true);
      break;
    case ReferenceType::sine:
      ref.frequency = r.number("frequency", 1.0, 0.0, kFreqMax);
      break;
    case ReferenceType::chirp:
      ref.time = r.number("time", 0.0, 0.0, kTimeMax);
      ref.f0 = r.number("f0", 0.1, 0.0, kFreqMax);
      ref.f1 = r.number("f1", 10.0, 0.0, kFreqMax);
      ref.duration = r.number("duration", 1.0, 0.0, kTimeMax, true);
      break;
    case ReferenceType::min_jerk:
      break;
  }
  r.finish();
}

void read_controller(MapReader m, double ts, const PlantParams& plant, ControllerParams& c) {
  const bool has_j = m.has_non_null("nominal_inertia");
  const bool has_alpha = m.has_non_null("alpha");
  if (has_j && has_alpha) {  // blamed on a --set that made the conflict, naming where the other is
    const bool by_set = m.overridden("nominal_inertia") && !m.overridden("alpha");
    m.fail(by_set ? "nominal_inertia" : "alpha", "exactly one of nominal_inertia and alpha (both given)",
           by_set ? "alpha is given at " + m.where("alpha") : "");
  }
  if (!has_j && !has_alpha) m.missing("nominal_inertia", "nominal_inertia > 0 or alpha > 0");
  c.nominal_torque_constant = m.number("nominal_torque_constant", std::nullopt, kPhysMin, kPhysMax);
  // α = J_mn·K_τ/(J_m·K_τn) in [1e-6, 1e6] either way it is given.
  const double j_per_alpha = plant.inertia * c.nominal_torque_constant / plant.torque_constant;
  if (has_j) {
    const double lo = std::max(kPhysMin, kAlphaMin * j_per_alpha), hi = std::min(kPhysMax, kAlphaMax * j_per_alpha);
    c.nominal_inertia = m.number("nominal_inertia", std::nullopt, lo, hi, false, false,
                                 "alpha = nominal_inertia*torque_constant/(inertia*nominal_torque_constant) in "
                                 "[1e-06, 1e+06]");
  } else {
    //  J_mn = α·J_m·K_τn/K_τ
    const double alpha = m.number("alpha", std::nullopt, kAlphaMin, kAlphaMax);
    c.nominal_inertia = alpha * j_per_alpha;
  }
  {
    MapReader d = m.child("dob");
    if (!d.node().IsDefined()) m.missing("dob", "{bandwidth, variant}");
    c.dob_variant = d.choice("variant", std::optional(DobVariant::paper), kVariants);
    const double g_max = kMaxGainProduct / ts;
    if (c.dob_variant == DobVariant::off) {
      c.dob_bandwidth = d.number("bandwidth", 0.0, 0.0, g_max, false, false, "bandwidth*sample_time <= 1e6");
    } else {
      c.dob_bandwidth = d.number("bandwidth", std::nullopt, 0.0, g_max, true, false, "bandwidth*sample_time <= 1e6");
    }
    d.finish();
  }
  {
    MapReader pd = m.child("pd");
    if (!pd.node().IsDefined()) m.missing("pd", "{kp, kd}");
    c.kp = pd.number("kp", std::nullopt, 0.0, kMaxGainProduct / (ts * ts), false, false, "kp*sample_time^2 <= 1e6");
    c.kd = pd.number("kd", std::nullopt, 0.0, kMaxGainProduct / ts, false, false, "kd*sample_time <= 1e6");
    c.derivative_on = pd.choice("derivative_on", std::optional(DerivativeOn::error), kDerivative);
    pd.finish();
  }
  read_reference(m.child("reference"), c.reference);
  c.standby = m.boolean("standby", false);
  m.finish();
}

void read_delay(MapReader m, DelayParams& d) {
  config::read_delay_fields(m, d);
  m.finish();
}

void read_network(MapReader m, const std::string& config_dir, NetworkParams& n) {
  n.domain = static_cast<int>(m.integer("domain", 0, 0, 232));
  n.profile = m.string("profile", std::string("loopback"));
  if (n.profile != "loopback") {
    // A path relative to the working directory, else to the scenario file; it must be a regular
    // file (a FIFO would block the node that opens it forever).
    std::filesystem::path p(n.profile);
    auto problem = regular_file_problem(p.string());
    if (problem && p.is_relative()) {
      const std::filesystem::path beside = std::filesystem::path(config_dir) / p;
      if (auto q = regular_file_problem(beside.string()); !q) {
        p = beside;
        problem.reset();
      }
    }
    if (problem) m.fail("profile", "'loopback' or the path of a Fast DDS XML profile file", *problem);
    n.profile = p.string();
  }
  read_delay(m.child("state_delay"), n.state_delay);
  read_delay(m.child("command_delay"), n.command_delay);
  {
    MapReader l = m.child("loss");
    n.loss.state = l.number("state", 0.0, 0.0, 1.0, false, true);
    n.loss.command = l.number("command", 0.0, 0.0, 1.0, false, true);
    n.loss.model = l.choice("model", std::optional(LossModel::bernoulli), kLoss);
    n.loss.burst_length = l.number("burst_length", 4.0, 1.0, kPhysicalBound);
    n.loss.seed = static_cast<std::uint64_t>(l.integer("seed", 7, 0, std::numeric_limits<std::int64_t>::max()));
    l.finish();
  }
  n.telemetry_batch = static_cast<int>(m.integer("telemetry_batch", 100, 1, 10000));
  n.lockstep_qos = m.choice("lockstep_qos", std::optional(LockstepQos::best_effort), kLockstepQos);
  read_security(m.child("security"), config_dir, n.security);
  m.finish();
}

// The value of a --set, parsed as YAML with the same structural rules as a file.
YAML::Node parse_override_value(const std::string& spec, const std::string& value) {
  const std::string shown = "--set " + printable(spec);
  if (!is_valid_utf8(value)) throw ConfigError(shown + ": the value is not valid UTF-8");
  try {
    check_yaml_structure(value);
    return YAML::Load(value);
  } catch (const YamlStructureError& e) {
    throw ConfigError(shown + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw ConfigError(shown + ": YAML error: " + e.msg);
  }
}

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// One component of a --set key path: a key, or a key and a list index ("axes[1]").
struct PathPart {
  std::string key;
  std::optional<std::size_t> index;
};

PathPart parse_part(const std::string& part, const std::string& shown, const std::string& path) {
  if (part.empty()) throw ConfigError(shown + ": empty component in key path '" + printable(path) + "'");
  PathPart out;
  std::string key = part;
  const auto open = part.find('[');
  if (open != std::string::npos && part.back() == ']' && open > 0) {
    const std::string digits = part.substr(open + 1, part.size() - open - 2);
    const bool numeric = !digits.empty() && digits.size() <= 4 && digits.find_first_not_of("0123456789") == std::string::npos;
    if (!numeric) throw ConfigError(shown + ": list index in '" + printable(part) + "' must be a number, e.g. axes[1]");
    out.index = static_cast<std::size_t>(std::stoul(digits));
    key = part.substr(0, open);
  }
  for (char c : key) {
    if (!is_key_char(c)) {
      throw ConfigError(shown + ": key path component '" + printable(part) + "' must be letters, digits and '_' (a list item: key[n])");
    }
  }
  out.key = key;
  return out;
}

// The node a --set walks into for `p` below `cur` (created as a mapping when missing; a list
// item must exist).
YAML::Node walk_into(YAML::Node cur, const PathPart& p, const std::string& walked, const std::string& shown,
                     const std::string& path, Source& src) {
  YAML::Node next = cur[p.key];
  if (p.index) {
    if (!next.IsDefined() || !next.IsSequence() || *p.index >= next.size()) {
      throw ConfigError(shown + ": '" + p.key + "' has no item [" + std::to_string(*p.index) + "], cannot set '" + path + "'");
    }
    YAML::Node item = next[*p.index];
    if (!item.IsMap()) throw ConfigError(shown + ": '" + walked + "' is not a mapping, cannot set '" + path + "'");
    return item;
  }
  if (!next.IsDefined() || next.IsNull()) {
    cur[p.key] = YAML::Node(YAML::NodeType::Map);
    next.reset(cur[p.key]);
    src.overridden.emplace(walked, path);  // a mapping this --set created
  } else if (!next.IsMap()) {
    throw ConfigError(shown + ": '" + walked + "' is not a mapping, cannot set '" + path + "'");
  }
  return next;
}

void apply_override(YAML::Node& root, const std::string& spec, Source& src) {
  const std::string shown = "--set " + printable(spec);
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(shown + ": expected key.path=value");
  }
  const std::string path = spec.substr(0, eq);
  const std::string value = spec.substr(eq + 1);
  std::vector<PathPart> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(parse_part(part, shown, path));
  if (path.back() == '.') throw ConfigError(shown + ": empty component in key path '" + printable(path) + "'");
  if (parts.back().index) throw ConfigError(shown + ": the last component names a key, not a list item");
  YAML::Node parsed = parse_override_value(spec, value);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    walked += (walked.empty() ? "" : ".") + parts[i].key + (parts[i].index ? "[" + std::to_string(*parts[i].index) + "]" : "");
    cur.reset(walk_into(cur, parts[i], walked, shown, path, src));
  }
  cur[parts.back().key] = parsed;
  src.overridden[path] = path;
}

// `name` becomes part of file names (<output.dir>/<name>-simulate): a safe file-name set only.
void check_name(MapReader& top, const std::string& name) {
  bool ok = !name.empty() && name.size() <= 100 && name[0] != '.';
  for (char c : name) {
    ok = ok && (is_key_char(c) || c == '.' || c == '-');
  }
  if (!ok) top.fail("name", "1 to 100 characters of [A-Za-z0-9._-], not starting with '.'");
}

Scenario build(YAML::Node root, Source& src, const std::string& config_dir,
               const std::vector<std::string>& overrides) {
  if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
    throw ConfigError(src.where("", root) + ": expected a YAML mapping at the top level, got " + show(root));
  }
  for (const auto& o : overrides) apply_override(root, o, src);
  if (!root.IsMap()) throw ConfigError(src.file + ": expected a YAML mapping at the top level");
  Scenario s;
  s.source_file = src.file;
  MapReader top(root, "", src);
  s.name = top.string("name", std::string("unnamed"));
  check_name(top, s.name);
  s.mode = top.choice("mode", std::optional(TimingMode::lockstep), kModes);
  s.duration = top.number("duration", std::nullopt, 0.0, kTimeMax, true);
  s.sample_time = top.number("sample_time", std::nullopt, 1e-7, 10.0);
  s.divergence_bound = top.number("divergence_bound", 1e3, 0.0, 1e12, true);
  const double ts = s.sample_time;
  read_robot(top, s,
             {[ts](MapReader m, PlantParams& p) { read_plant(m, ts, p); },
              [ts](MapReader m, const PlantParams& p, ControllerParams& c) { read_controller(m, ts, p, c); }});
  if (!s.robot) {
    if (!top.has("plant")) top.missing("plant", "the plant section");
    read_plant(top.child("plant"), s.sample_time, s.plant);
    if (!top.has("controller")) top.missing("controller", "the controller section");
    read_controller(top.child("controller"), s.sample_time, s.plant, s.controller);
  }
  read_network(top.child("network"), config_dir, s.network);
  if (top.has_non_null("about")) s.about = top.string("about", std::nullopt);
  read_faults(top, s);
  check_robot_faults(top, s);
  read_expectations(top, s);
  check_robot_expect(top, s);
  {
    MapReader rt = top.child("realtime");
    s.realtime.late_policy = rt.choice("late_policy", std::optional(LatePolicy::apply_late), kLate);
    s.realtime.try_fifo = rt.boolean("fifo", true);
    s.realtime.fifo_priority = static_cast<int>(rt.integer("fifo_priority", 80, 1, 99));
    s.realtime.fifo_threads = rt.choice("fifo_threads", std::optional(FifoThreads::all),
                                        {{"loop", FifoThreads::loop}, {"all", FifoThreads::all}});
    s.realtime.spin_us = rt.number("spin_us", std::min(20.0, 0.25 * s.sample_time * 1e6), 0.0, 0.5 * s.sample_time * 1e6);
    s.realtime.cpu = static_cast<int>(rt.integer("cpu", -1, -1, 1023));
    rt.finish();
  }
  {
    MapReader out = top.child("output");
    s.output_dir = out.string("dir", std::string("runs"));
    s.output_precision = static_cast<int>(out.integer("precision", 17, 3, 17));  // 17: bit-exact round trip
    out.finish();
  }
  top.finish();
  if (s.samples() < 1) {
    throw ConfigError(src.where("duration", root["duration"]) +
                      ": duration: expected at least one sample_time, got " + fmt(s.duration));
  }
  if (s.samples() > 100'000'000) {
    throw ConfigError(src.where("duration", root["duration"]) +
                      ": duration: expected at most 1e8 samples (duration/sample_time), got " +
                      std::to_string(s.samples()));
  }
  return s;
}

constexpr std::size_t kMaxConfigBytes = 1 << 20;

// Text checks before any YAML parsing: UTF-8 only, no NUL or other control characters
// (tab, newline and carriage return excepted), then the structural rules of yaml_structure.hpp.
YAML::Node parse_checked(const std::string& text, const std::string& shown) {
  auto line_at = [&](std::size_t pos) {
    return std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
  };
  if (const std::size_t bad = first_invalid_utf8(text); bad != std::string::npos) {
    throw ConfigError(shown + ":" + line_at(bad) + ": not valid UTF-8 text (byte " + std::to_string(bad) + ")");
  }
  if (const std::size_t bad = first_control_char(text, "\t\n\r"); bad != std::string::npos) {
    throw ConfigError(shown + ":" + line_at(bad) + ": control character " +
                      printable(std::string_view(text).substr(bad, 1)) + " (byte " + std::to_string(bad) + ")");
  }
  for (std::size_t i = text.find('\r'); i != std::string::npos; i = text.find('\r', i + 1)) {
    if (i + 1 == text.size() || text[i + 1] != '\n') {
      throw ConfigError(shown + ":" + line_at(i) + ": a carriage return without a line feed (old Mac line endings): " +
                        "write LF or CRLF line endings");
    }
  }
  try {
    check_yaml_structure(text);
  } catch (const YamlStructureError& e) {
    std::string loc = shown;
    if (e.line() > 0) loc += ":" + std::to_string(e.line());
    if (!e.key_path().empty()) loc += ": " + printable(e.key_path());
    throw ConfigError(loc + ": " + e.what());
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(shown + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(shown + ": YAML error: " + e.msg);
  }
}

Scenario build_checked(YAML::Node root, Source& src, const std::string& config_dir,
                       const std::vector<std::string>& overrides) {
  try {
    return build(std::move(root), src, config_dir, overrides);
  } catch (const YAML::Exception& e) {  // never expected; a clear message rather than an abort
    throw ConfigError(src.file + ": YAML error: " + e.msg);
  }
}

// A path as shown in messages: printable, and not more than 240 characters.
std::string shown_path(const std::string& path) {
  const std::string p = printable(path);
  if (p.size() <= 240) return p;
  auto boundary = [&](std::size_t i) {  // never split a UTF-8 sequence
    while (i < p.size() && (static_cast<unsigned char>(p[i]) & 0xC0) == 0x80) ++i;
    return i;
  };
  const std::size_t head = boundary(120), tail = boundary(p.size() - 117);
  return p.substr(0, head) + "..." + p.substr(tail);
}

}  // namespace

std::string resolve_scenario_path(const std::string& path) {
  std::error_code ec;
  if (path.empty() || path.find('/') != std::string::npos || std::filesystem::exists(path, ec)) return path;
  const std::string file = path.size() > 5 && path.compare(path.size() - 5, 5, ".yaml") == 0 ? path : path + ".yaml";
  try {
    for (const char* dir : {"config/paper/", "config/scenarios/"}) {
      const std::string candidate = data_file(dir + file);
      if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    }
  } catch (const InstallLayoutError&) {
    // no data directory: the name stays a path (and is not found)
  }
  return path;
}

Scenario load_scenario(const std::string& given, const std::vector<std::string>& overrides) {
  const std::string path = resolve_scenario_path(given);
  const std::string shown = shown_path(path);
  const FileText f = read_regular_file(path, kMaxConfigBytes);
  if (f.error && path == given && given.find('/') == std::string::npos && *f.error == "file not found") {
    std::string where = "config/paper or config/scenarios";
    try {
      where += " of " + printable(data_file("config"));
    } catch (const InstallLayoutError&) {
      // no data directory to name
    }
    throw ConfigError(shown + ": file not found (nor a shipped scenario of that name in " + where + ")");
  }
  if (f.error) throw ConfigError(shown + ": " + *f.error);
  Source src{shown, {}};
  YAML::Node root = parse_checked(f.text, shown);
  return build_checked(root, src, std::filesystem::path(path).parent_path().string(), overrides);
}

std::vector<std::string> plausibility_notes(const Scenario& s) {
  std::vector<std::string> notes;
  const std::size_t axes = s.robot ? s.axes.size() : 1;
  for (std::size_t i = 0; i < axes; ++i) {
    const PlantParams& p = s.robot ? s.axes[i].plant : s.plant;
    const std::string key = s.robot ? "axes[" + std::to_string(i) + "].plant.inertia" : "plant.inertia";
    if (p.inertia > 1.0) {
      notes.push_back(key + " = " + fmt(p.inertia) + " kg*m^2 is far above a servo motor's rotor (1e-5 to 1e-2): check the units");
    }
  }
  if (s.samples() > 1'000'000) {
    // ≈ 210 bytes per row at 17 digits (12 columns), per axis
    const double mb = 210.0 * static_cast<double>(s.samples()) * static_cast<double>(axes) * s.output_precision / 17.0 / 1e6;
    notes.push_back(std::to_string(s.samples()) + " samples (duration " + fmt(s.duration) + " s / sample_time " +
                    fmt(s.sample_time) + " s): trajectory.csv will take about " + fmt(std::round(mb)) +
                    " MB; was the duration meant in s?");
  }
  return notes;
}

void require_one_axis(const Scenario& s, const std::string& what) {
  if (!s.robot) return;
  throw ConfigError(s.source_file + ": robot: (" + std::to_string(s.axes.size()) + " axes): " + what +
                    " handles one axis so far; doblab simulate and doblab analyze run several axes (docs/design.md §12)");
}

std::string key_location(const std::string& path, const std::vector<std::string>& overrides,
                         const std::string& key_path) {
  for (auto o_it = overrides.rbegin(); o_it != overrides.rend(); ++o_it) {  // the last --set of it wins
    const std::string& o = *o_it;
    const std::string key = o.substr(0, o.find('='));
    if (key_path == key || key_path.rfind(key + ".", 0) == 0 || key.rfind(key_path + ".", 0) == 0) {
      return "--set " + printable(o);
    }
  }
  const std::string shown = shown_path(path);
  const FileText f = read_regular_file(path, kMaxConfigBytes);
  if (f.error) return shown;
  try {
    YAML::Node node = YAML::Load(f.text);
    std::size_t from = 0;
    while (from <= key_path.size()) {
      const std::size_t dot = std::min(key_path.find('.', from), key_path.size());
      if (!node.IsMap()) return shown;
      const std::string part = key_path.substr(from, dot - from);
      YAML::Node key, value;
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (it->first.IsScalar() && it->first.Scalar() == part) {
          key.reset(it->first);
          value.reset(it->second);
        }
      }
      if (!key.IsDefined()) return shown;
      if (dot == key_path.size()) return shown + ":" + std::to_string(key.Mark().line + 1);
      node.reset(value);
      from = dot + 1;
    }
  } catch (const YAML::Exception&) {
  }
  return shown;
}

Scenario load_scenario_from_string(const std::string& yaml_text, const std::string& display_name,
                                   const std::vector<std::string>& overrides) {
  const std::string shown = printable(display_name);
  if (yaml_text.size() > kMaxConfigBytes) {
    throw ConfigError(shown + ": text too large (" + std::to_string(yaml_text.size()) + " bytes, at most " +
                      std::to_string(kMaxConfigBytes) + ")");
  }
  Source src{shown, {}};
  YAML::Node root = parse_checked(yaml_text, shown);
  return build_checked(root, src, ".", overrides);
}

}  // namespace doblab
