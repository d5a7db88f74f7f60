#include "core/scenario/session.hpp"

#include <cstdio>
#include <random>

namespace doblab::runtime {

using nlohmann::json;

namespace {
json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json delay_json(const DelayParams& d) {
  json j{{"samples", d.samples}, {"fraction", d.fraction}, {"jitter", nullptr}};
  if (d.jitter) j["jitter"] = json{{"distribution", to_string(d.jitter->distribution)}, {"scale", d.jitter->scale}};
  return j;
}

// Only the keys that the reference type reads (the loader refuses the others).
json reference_json(const ReferenceParams& r) {
  json j{{"type", to_string(r.type)}, {"amplitude", r.amplitude}};
  switch (r.type) {
    case ReferenceType::step: j["time"] = r.time; break;
    case ReferenceType::smooth_step:
      j["time"] = r.time;
      j["duration"] = r.duration;
      break;
    case ReferenceType::sine: j["frequency"] = r.frequency; break;
    case ReferenceType::chirp:
      j["time"] = r.time;
      j["f0"] = r.f0;
      j["f1"] = r.f1;
      j["duration"] = r.duration;
      break;
    case ReferenceType::min_jerk: {
      j.erase("amplitude");
      json w = json::array();
      for (const Waypoint& p : r.waypoints) w.push_back({{"t", p.time}, {"position", p.position}});
      j["waypoints"] = w;
      break;
    }
  }
  return j;
}

// Walks two JSON values in key order and reports the first path where they differ.
std::optional<Difference> diff(const json& a, const json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    auto ia = a.begin();
    auto ib = b.begin();
    while (ia != a.end() || ib != b.end()) {
      if (ib == b.end() || (ia != a.end() && ia.key() < ib.key())) {
        return Difference{path.empty() ? ia.key() : path + "." + ia.key(), ia->dump(), "(missing)"};
      }
      if (ia == a.end() || ib.key() < ia.key()) {
        return Difference{path.empty() ? ib.key() : path + "." + ib.key(), "(missing)", ib->dump()};
      }
      if (auto d = diff(*ia, *ib, path.empty() ? ia.key() : path + "." + ia.key())) return d;
      ++ia;
      ++ib;
    }
    return std::nullopt;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (auto d = diff(a[i], b[i], path + "[" + std::to_string(i) + "]")) return d;
    }
    return std::nullopt;
  }
  if (a == b) return std::nullopt;
  return Difference{path.empty() ? "(root)" : path, a.dump(), b.dump()};
}
}  // namespace

// `faults:` as written (the keys of docs/design.md §8), so that the resolved text loads again.
json faults_json(const FaultTimeline& t) {
  json out = json::array();
  for (const Fault& f : t.faults) {
    json j{{"kind", to_string(f.kind)}};
    if (f.axis) j["axis"] = *f.axis;
    if (is_window(f.kind)) {
      j["from"] = f.from;
      j["to"] = f.to;
    } else {
      j["at"] = f.from;
    }
    switch (f.kind) {
      case FaultKind::delay:
        j["path"] = to_string(f.path);
        j.update(delay_json(f.delay));
        break;
      case FaultKind::loss:
        j["path"] = to_string(f.path);
        j["rate"] = f.rate;
        break;
      case FaultKind::sensor_bias:
        j["position"] = f.position;
        j["velocity"] = f.velocity;
        break;
      case FaultKind::sensor_noise:
        j["position_std"] = f.position_std;
        j["velocity_std"] = f.velocity_std;
        break;
      case FaultKind::load_pulse: j["torque"] = f.torque; break;
      case FaultKind::inertia_change: j["inertia"] = *f.value; break;
      case FaultKind::torque_constant_change: j["torque_constant"] = *f.value; break;
      case FaultKind::current_limit_change: j["current_limit"] = opt(f.value); break;
      case FaultKind::controller_restart: j["memory"] = to_string(f.memory); break;
      case FaultKind::payload_change: j["mass"] = *f.value; break;
      default: break;
    }
    out.push_back(j);
  }
  return out;
}

json plant_json(const PlantParams& p) {
  const auto& d = p.disturbance;
  json steps = json::array();
  for (const auto& l : d.load_steps) steps.push_back({{"time", l.time}, {"torque", l.torque}});
  return json{{"inertia", p.inertia},
        {"torque_constant", p.torque_constant},
        {"current_limit", opt(p.current_limit)},
        {"initial", {{"position", p.initial_position}, {"velocity", p.initial_velocity}}},
        {"disturbance",
         {{"load_steps", steps},
          {"sine", {{"amplitude", d.sine.amplitude}, {"frequency", d.sine.frequency}}},
          {"multisine",
           {{"amplitude", d.multisine.amplitude},
            {"base_frequency", d.multisine.period_samples > 0 ? json(d.multisine.base_frequency) : json(nullptr)},
            {"harmonics", d.multisine.harmonics.empty() ? json(nullptr) : json(d.multisine.harmonics)},
            {"start", d.multisine.start},
            {"phases", d.multisine.schroeder ? "schroeder" : "zero"}}},
          {"friction",
           {{"coulomb", d.friction.coulomb},
            {"coulomb_velocity", d.friction.coulomb_velocity},
            {"viscous", d.friction.viscous}}}}},
        {"sensor",
         {{"velocity_bandwidth", opt(p.sensor.velocity_bandwidth)},
          {"velocity_filter", to_string(p.sensor.velocity_filter)},
          {"velocity_noise_std", p.sensor.velocity_noise_std},
          {"encoder_counts", p.sensor.encoder_counts ? json(*p.sensor.encoder_counts) : json(nullptr)},
          {"seed", p.sensor.seed},
          {"position_delay",
           {{"samples", p.sensor.position_delay.samples}, {"fraction", p.sensor.position_delay.fraction}}}}},
        {"watchdog_samples", p.watchdog_samples},
        {"substeps", p.substeps}};
}

json controller_json(const ControllerParams& c) {
  return json{{"nominal_inertia", c.nominal_inertia},
        {"nominal_torque_constant", c.nominal_torque_constant},
        {"dob", {{"bandwidth", c.dob_bandwidth}, {"variant", to_string(c.dob_variant)}}},
        {"pd", {{"kp", c.kp}, {"kd", c.kd}, {"derivative_on", to_string(c.derivative_on)}}},
        {"reference", reference_json(c.reference)},
        {"standby", c.standby}};
}

json robot_json(const RobotParams& r) {
  json j{{"model", to_string(r.model)}, {"substeps", r.substeps}, {"controller_processes", to_string(r.controller_processes)}};
  if (r.model != RobotModel::planar_2r) return j;
  json links = json::array();
  for (const ArmLink& l : r.arm.links) {
    links.push_back({{"length", l.length}, {"mass", l.mass}, {"com", l.com}, {"inertia", l.inertia}});
  }
  j["gravity"] = r.arm.gravity;
  j["links"] = links;
  j["payload"] = r.arm.payload;
  return j;
}

// `plant` and `controller`, or with a robot `robot` and `axes` (a joint's plant takes no
// substeps on the arm: robot.substeps is the arm's).
void put_axes(const Scenario& s, json& j) {
  if (!s.robot) {
    j["plant"] = plant_json(s.plant);
    j["controller"] = controller_json(s.controller);
    return;
  }
  j["robot"] = robot_json(*s.robot);
  json axes = json::array();
  for (const AxisParams& a : s.axes) {
    json plant = plant_json(a.plant);
    if (s.robot->model == RobotModel::planar_2r) plant.erase("substeps");
    axes.push_back({{"plant", plant}, {"controller", controller_json(a.controller)}, {"expect", expectations_json(a.expect)}});
  }
  j["axes"] = axes;
}

json resolved_scenario(const Scenario& s) {
  const auto& n = s.network;
  json j{
      {"name", s.name},
      {"mode", to_string(s.mode)},
      {"duration", s.duration},
      {"sample_time", s.sample_time},
      {"divergence_bound", s.divergence_bound},
      {"network",
       {{"domain", n.domain},
        {"profile", n.profile},
        {"state_delay", delay_json(n.state_delay)},
        {"command_delay", delay_json(n.command_delay)},
        {"loss",
         {{"state", n.loss.state},
          {"command", n.loss.command},
          {"model", to_string(n.loss.model)},
          {"burst_length", n.loss.burst_length},
          {"seed", n.loss.seed}}},
        {"telemetry_batch", n.telemetry_batch},
        {"lockstep_qos", to_string(n.lockstep_qos)},
        {"security", security_json(n.security)}}},
      {"realtime",
       {{"late_policy", to_string(s.realtime.late_policy)},
        {"fifo", s.realtime.try_fifo},
        {"fifo_priority", s.realtime.fifo_priority},
        {"fifo_threads", s.realtime.fifo_threads == FifoThreads::loop ? "loop" : "all"},
        {"spin_us", s.realtime.spin_us},
        {"cpu", s.realtime.cpu}}},
      {"output", {{"dir", s.output_dir}, {"precision", s.output_precision}}},
      {"about", s.about.empty() ? json(nullptr) : json(s.about)},
      {"faults", faults_json(s.faults)},
      {"expect", expectations_json(s.expect)},
  };
  put_axes(s, j);
  return j;
}

std::string canonical_text(const Scenario& s) {
  json j = resolved_scenario(s);
  j["network"].erase("profile");
  j["network"].erase("security");  // host-local paths; nodes without it never meet anyway
  j["realtime"].erase("fifo");
  j["realtime"].erase("fifo_priority");
  j["realtime"].erase("fifo_threads");
  j["realtime"].erase("spin_us");
  j["realtime"].erase("cpu");
  j.erase("output");
  return j.dump();
}

std::string digest_of(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 0x100000001b3ULL;
  }
  return run_id_text(h);
}

std::uint64_t new_run_id() {
  std::random_device rd;
  std::uint64_t id = 0;
  while (id == 0) id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return id;
}

std::string run_id_text(std::uint64_t id) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(id));
  return buf;
}

std::optional<std::uint64_t> parse_run_id(const std::string& text) {
  if (text.empty() || text.size() > 16) return std::nullopt;
  std::uint64_t v = 0;
  for (char ch : text) {
    int d = -1;
    if (ch >= '0' && ch <= '9') d = ch - '0';
    if (ch >= 'a' && ch <= 'f') d = ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') d = ch - 'A' + 10;
    if (d < 0) return std::nullopt;
    v = v * 16 + static_cast<std::uint64_t>(d);
  }
  if (v == 0) return std::nullopt;
  return v;
}

std::string partition_of(std::uint64_t run_id) { return "doblab." + run_id_text(run_id); }

std::optional<Difference> first_difference(const std::string& ours, const std::string& theirs) {
  const json a = json::parse(ours, nullptr, false);
  const json b = json::parse(theirs, nullptr, false);
  if (a.is_discarded() || b.is_discarded()) {
    if (ours == theirs) return std::nullopt;
    return Difference{"(scenario text)", "unreadable", "unreadable"};
  }
  return diff(a, b, "");
}

std::string encode_tag(const PeerTag& t) {
  return "doblab/1;role=" + t.role + ";run=" + run_id_text(t.run_id) + ";digest=" + t.digest;
}

std::optional<PeerTag> decode_tag(const std::string& text) {
  const std::string prefix = "doblab/1;";
  if (text.rfind(prefix, 0) != 0 || text.size() > 200) return std::nullopt;
  PeerTag t;
  std::size_t pos = prefix.size();
  bool have_run = false;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find(';', pos), text.size());
    const std::string field = text.substr(pos, end - pos);
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) return std::nullopt;
    const std::string key = field.substr(0, eq), value = field.substr(eq + 1);
    if (key == "role") t.role = value;
    if (key == "digest") t.digest = value;
    if (key == "run") {
      const auto id = parse_run_id(value);
      if (!id) return std::nullopt;
      t.run_id = *id;
      have_run = true;
    }
    pos = end + 1;
  }
  if (t.role.empty() || !have_run) return std::nullopt;
  return t;
}

}  // namespace doblab::runtime
