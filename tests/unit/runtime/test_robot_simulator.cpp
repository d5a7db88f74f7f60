// Several axes in simulate (docs/design.md §12):
// - one `independent` axis equals today's single-axis simulate bit for bit (delays, loss, friction);
// - every sample of the coupled arm equals an independent integration of the §12 equations
//   (re-written here in long double from the recorded state and current, the same RK4 steps per
//   ZoH piece), with friction, gravity, a payload change and a fractional command delay.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "core/runtime/robot_simulator.hpp"
#include "core/runtime/simulator.hpp"
#include "core/scenario/config.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

// fig6_regulation.yaml with its plant and controller moved into axes: [{plant, controller}].
std::string as_one_axis_robot(const std::string& path) {
  YAML::Node root = YAML::Load(test::read_text(path));
  YAML::Node axis;
  axis["plant"] = root["plant"];
  axis["controller"] = root["controller"];
  root.remove("plant");
  root.remove("controller");
  root["robot"]["model"] = "independent";
  root["axes"].push_back(axis);
  YAML::Emitter out;
  out << root;
  return out.c_str();
}

void expect_same_record(const SampleRecord& a, const SampleRecord& b) {
  const double x[] = {a.plant.q, a.plant.qdot, a.plant.q_meas, a.plant.v_meas, a.plant.current_applied, a.plant.tau_dis,
                      a.controller.current, a.controller.tau_hat, a.controller.q_ref, a.controller.qdd_des};
  const double y[] = {b.plant.q, b.plant.qdot, b.plant.q_meas, b.plant.v_meas, b.plant.current_applied, b.plant.tau_dis,
                      b.controller.current, b.controller.tau_hat, b.controller.q_ref, b.controller.qdd_des};
  for (std::size_t i = 0; i < std::size(x); ++i) ASSERT_EQ(x[i], y[i]) << "field " << i << " at k = " << a.plant.k;
  ASSERT_EQ(a.plant.k, b.plant.k);
  ASSERT_EQ(a.state_delivered, b.state_delivered);
  ASSERT_EQ(a.command_delivered, b.command_delivered);
}

}  // namespace

TEST(RobotSimulator, OneIndependentAxisEqualsTheSingleAxisSimulateBitForBit) {
  const std::string robot = as_one_axis_robot(test::paper("fig6_regulation.yaml"));
  const std::vector<std::vector<std::string>> variants = {
      {},
      {"network.command_delay.samples=1", "network.command_delay.fraction=0.37", "network.state_delay.fraction=0.2"},
      {"network.loss.state=0.05", "network.loss.command=0.05", "network.loss.seed=11"},
  };
  for (const auto& o : variants) {
    const Scenario single = load_scenario(test::paper("fig6_regulation.yaml"), o);
    const Scenario axes = load_scenario_from_string(robot, "robot.yaml", o);
    ASSERT_TRUE(axes.robot);
    const SimulationResult a = simulate(single);
    std::vector<SampleRecord> b;
    const RobotSimulation r = simulate_robot(axes, [&](std::size_t axis, const SampleRecord& rec) {
      ASSERT_EQ(axis, 0u);
      b.push_back(rec);
    });
    ASSERT_EQ(a.samples.size(), b.size());
    for (std::size_t k = 0; k < b.size(); ++k) expect_same_record(a.samples[k], b[k]);
    EXPECT_EQ(r.axes[0].states_lost, a.states_lost);
    EXPECT_EQ(r.axes[0].commands_lost, a.commands_lost);
    EXPECT_EQ(r.diverged, a.diverged);
  }
}

// A fault with `axis: i` is joint i's alone: two independent axes, a sensor bias and a state loss
// window on joint 1, a load pulse on joint 0 — each joint equals the single-axis simulate with
// only its own faults, bit for bit (the fault keeps its index: its random stream is the same).
TEST(RobotSimulator, AFaultWithAnAxisIsThatJointsAlone) {
  const std::string one = as_one_axis_robot(test::paper("fig6_regulation.yaml"));
  YAML::Node root = YAML::Load(one);
  root["axes"].push_back(YAML::Clone(root["axes"][0]));
  root["axes"][1]["controller"]["dob"]["bandwidth"] = 500.0;  // the joints differ
  const auto yaml = [](YAML::Node n) {
    YAML::Emitter out;
    out << n;
    return std::string(out.c_str());
  };
  root["faults"] = YAML::Load(
      "[{kind: load_pulse, from: 0.05, to: 0.1, torque: 0.2, axis: 0},"
      " {kind: sensor_bias, from: 0.08, to: 0.12, position: 0.01, axis: 1},"
      " {kind: loss, from: 0.1, to: 0.15, path: state, rate: 0.3, axis: 1}]");
  const std::vector<std::string> o{"duration=0.2"};
  const Scenario two = load_scenario_from_string(yaml(root), "two.yaml", o);
  std::vector<std::vector<SampleRecord>> got(2);
  simulate_robot(two, [&](std::size_t axis, const SampleRecord& rec) { got[axis].push_back(rec); });
  for (std::size_t i = 0; i < 2; ++i) {
    Scenario single = axis_scenario(two, i);  // the joint alone, with its own faults
    ASSERT_EQ(single.faults.faults.size(), i == 0 ? 1u : 2u);
    const SimulationResult want = simulate(single);
    ASSERT_EQ(want.samples.size(), got[i].size());
    for (std::size_t k = 0; k < got[i].size(); ++k) expect_same_record(want.samples[k], got[i][k]);
  }
  // and the faults act, each on its joint only (against the robot without them): at k = 500 the
  // load pulse of joint 0 has begun (T_s = 1e-4 s), at k = 800 the bias of joint 1.
  Scenario calm = two;
  calm.faults.faults.clear();
  std::vector<std::vector<SampleRecord>> ref(2);
  simulate_robot(calm, [&](std::size_t axis, const SampleRecord& rec) { ref[axis].push_back(rec); });
  EXPECT_NEAR(got[0][500].plant.tau_dis - ref[0][500].plant.tau_dis, 0.2, 1e-12);
  EXPECT_EQ(got[1][500].plant.tau_dis, ref[1][500].plant.tau_dis);
  EXPECT_NEAR((got[1][800].plant.q_meas - got[1][800].plant.q) - (ref[1][800].plant.q_meas - ref[1][800].plant.q), 0.01, 1e-12);
  EXPECT_EQ(got[0][499].plant.q_meas, ref[0][499].plant.q_meas);
}

namespace {

using ld = long double;

// The §12 arm, written again: a1..a3, b1, b2, M, C·q̇, G, and each joint's τ.
struct ReferenceArm {
  ld l1, l2, m1, m2, c1, c2, i1, i2, g, jm1, jm2;
  ld mp;
  ld kt[2], fc[2], vs[2], b[2];

  void accel(const ld q[2], const ld v[2], const ld cur[2], ld out[2]) const {
    const ld a1 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2) + mp * (l1 * l1 + l2 * l2);
    const ld a2 = m2 * l1 * c2 + mp * l1 * l2, a3 = i2 + m2 * c2 * c2 + mp * l2 * l2;
    const ld gb1 = m1 * c1 + m2 * l1 + mp * l1, gb2 = m2 * c2 + mp * l2;
    const ld cq = std::cos(q[1]), sq = std::sin(q[1]);
    const ld m11 = a1 + 2 * a2 * cq + jm1, m12 = a3 + a2 * cq, m22 = a3 + jm2;
    const ld h1 = -a2 * sq * (2 * v[0] * v[1] + v[1] * v[1]), h2 = a2 * sq * v[0] * v[0];
    const ld g1 = gb1 * g * std::cos(q[0]) + gb2 * g * std::cos(q[0] + q[1]), g2 = gb2 * g * std::cos(q[0] + q[1]);
    ld tau[2];
    for (int i = 0; i < 2; ++i) tau[i] = kt[i] * cur[i] - fc[i] * std::tanh(v[i] / vs[i]) - b[i] * v[i];
    const ld r1 = tau[0] - h1 - g1, r2 = tau[1] - h2 - g2, det = m11 * m22 - m12 * m12;
    out[0] = (m22 * r1 - m12 * r2) / det;
    out[1] = (m11 * r2 - m12 * r1) / det;
  }

  // `steps` RK4 steps over h.
  void rk4(ld q[2], ld v[2], const ld cur[2], ld h, int steps) const {
    const ld dt = h / steps;
    for (int s = 0; s < steps; ++s) {
      ld k1q[2], k1v[2], k2q[2], k2v[2], k3q[2], k3v[2], k4q[2], k4v[2], qq[2], vv[2];
      accel(q, v, cur, k1v);
      for (int i = 0; i < 2; ++i) k1q[i] = v[i], qq[i] = q[i] + dt / 2 * k1q[i], vv[i] = v[i] + dt / 2 * k1v[i];
      accel(qq, vv, cur, k2v);
      for (int i = 0; i < 2; ++i) k2q[i] = vv[i];
      for (int i = 0; i < 2; ++i) qq[i] = q[i] + dt / 2 * k2q[i], vv[i] = v[i] + dt / 2 * k2v[i];
      accel(qq, vv, cur, k3v);
      for (int i = 0; i < 2; ++i) k3q[i] = vv[i];
      for (int i = 0; i < 2; ++i) qq[i] = q[i] + dt * k3q[i], vv[i] = v[i] + dt * k3v[i];
      accel(qq, vv, cur, k4v);
      for (int i = 0; i < 2; ++i) k4q[i] = vv[i];
      for (int i = 0; i < 2; ++i) {
        q[i] += dt / 6 * (k1q[i] + 2 * k2q[i] + 2 * k3q[i] + k4q[i]);
        v[i] += dt / 6 * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
      }
    }
  }
};

const char* kArm = R"(name: arm
mode: lockstep
duration: 0.4
sample_time: 1.0e-3
robot:
  model: planar_2r
  gravity: 9.81
  substeps: 8
  links:
    - {length: 0.30, mass: 2.0, com: 0.15, inertia: 0.015}
    - {length: 0.25, mass: 1.0, com: 0.11, inertia: 0.005}
  payload: 0.1
axes:
  - plant:
      inertia: 0.003
      torque_constant: 1.2
      initial: {position: -0.4}
      disturbance: {friction: {coulomb: 0.05, coulomb_velocity: 0.02, viscous: 0.01}}
    controller: {nominal_inertia: 0.2, nominal_torque_constant: 1.0, dob: {bandwidth: 300.0}, pd: {kp: 400.0, kd: 40.0},
                 reference: {type: min_jerk, waypoints: [{t: 0.0, position: -0.4}, {t: 0.3, position: 0.3}]}}
  - plant: {inertia: 0.002, torque_constant: 0.8, initial: {position: 1.0}, disturbance: {friction: {viscous: 0.004}}}
    controller: {nominal_inertia: 0.04, nominal_torque_constant: 1.0, dob: {bandwidth: 300.0}, pd: {kp: 400.0, kd: 40.0},
                 reference: {type: step, amplitude: 0.4, time: 0.05}}
faults:
  - {kind: payload_change, at: 0.2, mass: 0.6}
)";

}  // namespace

// Every sample k: from the recorded (q, q̇) at t_k and the currents in effect on [t_k, t_k+1)
// (the previous command until the delayed one takes effect), the reference reaches the recorded
// state at t_k+1 within 1e-12: M, C, G, each joint's K_τ and friction, gravity, the payload from
// its sample on, the pieces' split and their RK4 step counts, and which joint is which.
TEST(RobotSimulator, TheArmFollowsTheTwoLinkEquationsSampleBySample) {
  for (const double fraction : {0.0, 0.3}) {
    const Scenario s = load_scenario_from_string(kArm, "arm.yaml", {"network.command_delay.fraction=" + std::to_string(fraction)});
    std::vector<std::array<SampleRecord, 2>> recs;
    simulate_robot(s, [&](std::size_t axis, const SampleRecord& r) {
      if (axis == 0) recs.push_back({});
      recs.back()[axis] = r;
    });
    ASSERT_EQ(recs.size(), 400u);
    ReferenceArm ref{0.30L, 0.25L, 2.0L, 1.0L, 0.15L, 0.11L, 0.015L, 0.005L, 9.81L, 0.003L, 0.002L, 0.1L,
                     {1.2L, 0.8L}, {0.05L, 0.0L}, {0.02L, 0.01L}, {0.01L, 0.004L}};
    double worst = 0.0;
    for (std::size_t k = 0; k + 1 < recs.size(); ++k) {
      ref.mp = k >= 200 ? 0.6L : 0.1L;
      ld q[2] = {recs[k][0].plant.q, recs[k][1].plant.q}, v[2] = {recs[k][0].plant.qdot, recs[k][1].plant.qdot};
      const ld held[2] = {k == 0 ? 0.0L : ld(recs[k - 1][0].controller.current), k == 0 ? 0.0L : ld(recs[k - 1][1].controller.current)};
      const ld now[2] = {recs[k][0].controller.current, recs[k][1].controller.current};
      if (fraction == 0.0) {
        ref.rk4(q, v, now, 1e-3L, 8);
      } else {  // [0, 0.3): the previous command, 3 steps; [0.3, 1): this one, 6 steps
        ref.rk4(q, v, held, 0.3e-3L, 3);
        ref.rk4(q, v, now, 0.7e-3L, 6);
      }
      for (int i = 0; i < 2; ++i) {
        worst = std::max(worst, std::abs(static_cast<double>(q[i]) - recs[k + 1][i].plant.q));
        worst = std::max(worst, std::abs(static_cast<double>(v[i]) - recs[k + 1][i].plant.qdot) * 1e-3);
      }
    }
    EXPECT_LT(worst, 1e-12) << "command delay fraction " << fraction;
    EXPECT_GT(std::abs(recs.back()[0].plant.q - recs.front()[0].plant.q), 0.5);  // it moved
  }
}
