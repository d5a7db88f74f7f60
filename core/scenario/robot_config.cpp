#include "core/scenario/robot_config.hpp"

#include <cmath>

#include "core/scenario/expectation_config.hpp"

namespace doblab {
namespace {

using config::MapReader;

constexpr int kMaxArmSubsteps = 256;
constexpr double kMaxArmRk4Rate = 2.0;  // (F_c/v_s or b)·T_s/(M_ii,min·substeps); RK4 is stable to 2.78
const config::Options<RobotModel> kModels{{"planar_2r", RobotModel::planar_2r}, {"independent", RobotModel::independent}};
const config::Options<ControllerProcesses> kProcesses{{"per_axis", ControllerProcesses::per_axis},
                                                     {"one", ControllerProcesses::one}};

ArmLink read_link(MapReader m) {
  ArmLink l;
  l.length = m.number("length", std::nullopt, 0.0, 1e3, true);
  l.mass = m.number("mass", std::nullopt, 0.0, 1e6, true);
  l.com = m.number("com", std::nullopt, 0.0, l.length, false, false, "from the joint, at most the link's length");
  l.inertia = m.number("inertia", std::nullopt, 0.0, 1e6, true, false, "about the centre of mass");
  m.finish();
  return l;
}

// det M(q) is concave in cos q2, so its minimum over q is at cos q2 = ±1.
bool positive_definite(const Planar2rParams& p) {
  const Planar2r arm(p);
  for (const double q2 : {0.0, M_PI}) {
    const Eigen::Matrix2d m = arm.mass(Eigen::Vector2d(0.0, q2));
    if (!(m(0, 0) > 0.0 && m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) > 0.0)) return false;
  }
  return true;
}

void read_arm(MapReader& r, RobotParams& robot) {
  robot.arm.gravity = r.number("gravity", 9.81, 0.0, 1e3);
  const YAML::Node links = r.raw("links");
  if (!r.has("links")) r.missing("links", "two links {length, mass, com, inertia}");
  if (!links.IsSequence() || links.size() != 2) r.fail("links", "a list of two links {length, mass, com, inertia}");
  for (std::size_t i = 0; i < 2; ++i) {
    robot.arm.links[i] = read_link(MapReader(links[i], r.key_path("links[" + std::to_string(i) + "]"), r.source()));
  }
  robot.arm.payload = r.number("payload", 0.0, 0.0, 1e6);
}

void refuse_unless_arm(MapReader& r, const RobotParams& robot) {
  if (robot.model == RobotModel::planar_2r) return;
  for (const char* key : {"gravity", "links", "payload"}) {
    if (r.has(key)) r.fail(key, "no robot." + std::string(key) + " with model: independent", "it belongs to planar_2r");
  }
}

// Keys of a joint of the coupled arm that the arm's integration does not model.
void check_arm_joint(MapReader& plant, const PlantParams& p) {
  if (plant.has("substeps")) plant.fail("substeps", "no plant.substeps on a planar_2r joint", "robot.substeps is the arm's");
  if (p.sensor.velocity_bandwidth && p.sensor.velocity_filter == VelocityFilter::analog) {
    plant.fail("sensor", "a digital velocity filter on a planar_2r joint", "the analog filter is not modelled for the arm");
  }
  if (p.sensor.position_delay.samples > 0 || p.sensor.position_delay.fraction > 0.0) {
    plant.fail("sensor", "no position_delay on a planar_2r joint", "not modelled for the arm");
  }
}

// Switching times at k = round(t/T_s): the step reference's time and the load steps.
void round_switching_times(double ts, AxisParams& a) {
  auto at_sample = [ts](double t) { return static_cast<double>(config::sample_of(t, ts)) * ts; };
  if (a.controller.reference.type == ReferenceType::step) a.controller.reference.time = at_sample(a.controller.reference.time);
  for (LoadStep& l : a.plant.disturbance.load_steps) l.time = at_sample(l.time);
}

// The joint's friction against the smallest inertia it can see: RK4 stays stable at the arm's step.
void check_arm_friction(MapReader& plant, const RobotParams& robot, std::size_t joint, const PlantParams& p, double ts) {
  const double m_min = Planar2r(robot.arm).diagonal_range(static_cast<int>(joint)).first;
  const Friction& f = p.disturbance.friction;
  const double h = ts / robot.substeps;
  const double rate = std::max(f.coulomb / f.coulomb_velocity, f.viscous) * h / m_min;
  if (rate > kMaxArmRk4Rate) {
    plant.fail("disturbance", "friction with (coulomb/coulomb_velocity or viscous)*sample_time/(M_ii,min*robot.substeps) <= 2",
               "got " + config::fmt(rate) + " at M_ii,min = " + config::fmt(m_min) + "; raise robot.substeps");
  }
}

void read_axes(MapReader& top, Scenario& s, const AxisReaders& read) {
  const YAML::Node list = top.raw("axes");
  const bool arm = s.robot->model == RobotModel::planar_2r;
  if (!top.has("axes")) top.missing("axes", arm ? "two joints {plant, controller}" : "1 to 64 axes {plant, controller}");
  if (!list.IsSequence() || list.size() == 0 || list.size() > kMaxAxes || (arm && list.size() != 2)) {
    top.fail("axes", arm ? "a list of two joints {plant, controller} (planar_2r)" : "a list of 1 to 64 axes {plant, controller}");
  }
  std::vector<MapReader> entries;
  for (std::size_t i = 0; i < list.size(); ++i) {
    entries.emplace_back(list[i], "axes[" + std::to_string(i) + "]", top.source());
    MapReader& e = entries.back();
    if (!e.has("plant")) e.missing("plant", "the joint's plant section");
    AxisParams a;
    MapReader plant = e.child("plant");
    read.plant(plant, a.plant);
    if (arm) check_arm_joint(plant, a.plant);
    s.axes.push_back(a);
  }
  if (arm) {
    for (std::size_t i = 0; i < 2; ++i) s.robot->arm.rotor[i] = s.axes[i].plant.inertia;
    for (std::size_t i = 0; i < 2; ++i) {
      MapReader plant = entries[i].child("plant");
      check_arm_friction(plant, *s.robot, i, s.axes[i].plant, s.sample_time);
    }
  }
  const Eigen::Vector2d q0 = arm ? Eigen::Vector2d(s.axes[0].plant.initial_position, s.axes[1].plant.initial_position)
                                 : Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    MapReader& e = entries[i];
    if (!e.has("controller")) e.missing("controller", "the joint's controller section");
    PlantParams effective = s.axes[i].plant;
    if (arm) effective.inertia = Planar2r(s.robot->arm).mass(q0)(static_cast<int>(i), static_cast<int>(i));
    read.controller(e.child("controller"), effective, s.axes[i].controller);
    Scenario joint = s;  // its sample_time and duration bound the windows
    read_expectations(e, joint);
    s.axes[i].expect = joint.expect;
    e.finish();
    round_switching_times(s.sample_time, s.axes[i]);
  }
}

}  // namespace

void read_robot(MapReader& top, Scenario& s, const AxisReaders& read) {
  if (!top.has_non_null("robot")) {
    if (top.has("axes")) top.fail("axes", "no axes without robot: (a single axis is plant: and controller:)");
    return;
  }
  for (const char* key : {"plant", "controller"}) {
    if (top.has(key)) top.fail(key, "no top-level " + std::string(key) + ": with robot:", "each joint's is under axes[i]");
  }
  MapReader r = top.child("robot");
  RobotParams robot;
  robot.model = r.choice<RobotModel>("model", std::nullopt, kModels);
  robot.substeps = static_cast<int>(r.integer("substeps", 8, 1, kMaxArmSubsteps));
  robot.controller_processes = r.choice<ControllerProcesses>("controller_processes", ControllerProcesses::per_axis, kProcesses);
  if (robot.model == RobotModel::planar_2r) read_arm(r, robot);
  refuse_unless_arm(r, robot);
  r.finish();
  s.robot = robot;
  read_axes(top, s, read);
  if (robot.model == RobotModel::planar_2r && !positive_definite(s.robot->arm)) {
    r.fail("links", "links for which M(q) is positive definite at every q");
  }
  s.plant = s.axes[0].plant;
  s.controller = s.axes[0].controller;
}

void check_robot_expect(MapReader& top, const Scenario& s) {
  if (!s.robot) return;
  const Expectations& x = s.expect;
  if (!x.figures.empty() || !x.windows.empty() || !x.predicted.empty() || x.stable) {
    MapReader e = top.child("expect");
    e.fail(x.stable ? "stable" : !x.figures.empty() ? x.figures[0].key : !x.windows.empty() ? "windows" : "predicted",
           "only diverged, complete, classification and events in a robot's top-level expect:",
           "a joint's figures, windows, stability and prediction go under axes[i].expect");
  }
}

namespace {
// The kinds a joint of a robot takes (`axis: i`): its links and its sensor, which its own plant
// loop applies in `simulate` and over DDS alike; an independent joint also its load.
bool joint_fault(FaultKind k, RobotModel model) {
  switch (k) {
    case FaultKind::delay:
    case FaultKind::loss:
    case FaultKind::sensor_freeze:
    case FaultKind::sensor_bias:
    case FaultKind::sensor_noise: return true;
    case FaultKind::load_pulse: return model == RobotModel::independent;
    default: return false;
  }
}
}  // namespace

void check_robot_faults(MapReader& top, const Scenario& s) {
  const YAML::Node list = top.raw("faults");
  for (const Fault& f : s.faults.faults) {
    MapReader m(list[f.index], "faults[" + std::to_string(f.index) + "]", top.source());
    if (f.axis && !s.robot) m.fail("axis", "no axis without robot: (a single axis)");
    if (s.robot && f.kind != FaultKind::payload_change) {
      if (!joint_fault(f.kind, s.robot->model)) {
        m.fail("kind", std::string("payload_change, or with an axis delay, loss, sensor_freeze, sensor_bias, sensor_noise") +
                           (s.robot->model == RobotModel::independent ? ", load_pulse" : ""),
               "the other kinds are one axis's so far (docs/design.md §12)");
      }
      if (!f.axis) m.missing("axis", "the joint the fault is about, 0.." + std::to_string(s.axes.size() - 1));
      if (*f.axis >= s.axes.size()) {
        m.fail("axis", "a joint of the robot, 0.." + std::to_string(s.axes.size() - 1));
      }
      continue;
    }
    if (f.kind == FaultKind::payload_change) {
      if (f.axis) m.fail("axis", "no axis: payload_change is the whole arm's");
      if (!s.robot || s.robot->model != RobotModel::planar_2r) {
        m.fail("kind", "payload_change only with robot: {model: planar_2r}");
      }
      Planar2rParams p = s.robot->arm;
      p.payload = *f.value;
      if (!positive_definite(p)) m.fail("mass", "a payload for which M(q) stays positive definite");
    }
  }
}

}  // namespace doblab
