// The in-process simulator against independent models of docs/design.md §2:
// - closed loop: T_o(z) = L_o/(1+L_o), L_o = C(z)·C_i(z)·G_P(z), as a difference equation;
// - an independent high-accuracy implementation (long double, fine RK4, equations re-derived);
// - delays (a whole sample = z⁻¹, a fraction splits the ZoH interval exactly);
// - behaviour of the paper scenarios, through the real CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/loop/controller.hpp"
#include "core/rundir/run_output.hpp"
#include "core/model/servo_plant.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using ld = long double;

namespace {

// ---------------- polynomial arithmetic (coefficients in descending powers of z) ----------------
using Poly = std::vector<ld>;

Poly mul(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Poly add(Poly a, Poly b) {
  if (a.size() < b.size()) std::swap(a, b);
  const std::size_t off = a.size() - b.size();
  for (std::size_t i = 0; i < b.size(); ++i) a[off + i] += b[i];
  return a;
}

// y = (N/D)·u for a causal N/D (deg N ≤ deg D), zero initial conditions.
std::vector<ld> filter(Poly n, const Poly& d, const std::vector<ld>& u) {
  n.insert(n.begin(), d.size() - n.size(), 0.0L);
  std::vector<ld> y(u.size(), 0.0L);
  for (std::size_t k = 0; k < u.size(); ++k) {
    ld acc = 0.0L;
    for (std::size_t i = 0; i < n.size() && i <= k; ++i) acc += n[i] * u[k - i];
    for (std::size_t i = 1; i < d.size() && i <= k; ++i) acc -= d[i] * y[k - i];
    y[k] = acc / d[0];
  }
  return y;
}

// T_o(z) for the scenario's gains, α, g, T_s (docs/design.md §2, Eq. 15).
std::pair<Poly, Poly> closed_loop(const Scenario& s) {
  const ld T = s.sample_time, kp = s.controller.kp, kd = s.controller.kd, g = s.controller.dob_bandwidth;
  const ld al = static_cast<ld>(s.controller.nominal_inertia) * s.plant.torque_constant /
                (static_cast<ld>(s.plant.inertia) * s.controller.nominal_torque_constant);
  const ld x = al * g * T;
  const Poly c_num{kp * T + kd, -kd}, c_den{T, 0.0L};                  // K_P + K_D(z−1)/(T z)
  const Poly ci_num{al * (1.0L + g * T), -al}, ci_den{1.0L, -(1.0L - x)};  // α((1+gT)z−1)/(z−(1−x))
  const Poly gp_num{T * T / 2.0L, T * T / 2.0L}, gp_den{1.0L, -2.0L, 1.0L};  // T²/2 (z+1)/(z−1)²
  const Poly n = mul(mul(c_num, ci_num), gp_num);
  const Poly d = mul(mul(c_den, ci_den), gp_den);
  return {n, add(d, n)};
}

void expect_matches_closed_loop(const Scenario& s, double tol) {
  const SimulationResult r = simulate(s);
  ASSERT_FALSE(r.diverged);
  const auto [n, d] = closed_loop(s);
  std::vector<ld> ref(r.samples.size());
  for (std::size_t k = 0; k < ref.size(); ++k) ref[k] = r.samples[k].controller.q_ref;
  const auto q = filter(n, d, ref);
  const double amp = s.controller.reference.amplitude;
  double worst = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    worst = std::max(worst, static_cast<double>(std::abs(q[k] - static_cast<ld>(r.samples[k].plant.q))));
  }
  EXPECT_LE(worst, tol * std::abs(amp)) << s.name;
  // Sanity: the response does move (a wrong T_o cannot pass by comparing zeros).
  EXPECT_GT(std::abs(r.samples.back().plant.q), 0.5 * std::abs(amp));
}

}  // namespace

TEST(SimulatorClosedLoop, Fig5StepEqualsToOfZ) {
  expect_matches_closed_loop(test::paper_scenario("fig5.yaml"), 1e-9);
}

TEST(SimulatorClosedLoop, Fig6FrictionlessStepEqualsToOfZ) {
  expect_matches_closed_loop(test::paper_scenario("fig6_regulation.yaml", test::frictionless()), 1e-9);
  expect_matches_closed_loop(test::paper_scenario("fig6_regulation_g15000.yaml", test::frictionless()), 1e-9);
  expect_matches_closed_loop(test::paper_scenario("fig6_regulation_alpha005.yaml", test::frictionless()), 1e-9);
}

TEST(SimulatorClosedLoop, NonUnitAlphaAndTorqueConstantEqualsToOfZ) {
  expect_matches_closed_loop(test::paper_scenario("fig5.yaml", {"controller.alpha=2.0",
                                                                "controller.nominal_torque_constant=0.3",
                                                                "controller.dob.bandwidth=400",
                                                                "controller.reference.amplitude=-0.7"}),
                             1e-9);
}

// ---------------- independent high-accuracy implementation of docs/design.md §2 ----------------
namespace {

struct Truth {
  std::vector<ld> q;  // q(t_k) until divergence (inclusive of the first sample beyond the bound)
};

// Re-derived from docs/design.md §2, independent of core: long double, RK4 with `m` sub-steps per
// sample (per ZoH piece proportionally), load steps on sample boundaries, ideal velocity.
// Command path delay (d + f)·T_s: on interval k the plant applies I[k−d−1] on [0, f·T_s) and
// I[k−d] on [f·T_s, T_s).
Truth reference_run(const Scenario& s, int m, int delay_samples = 0, ld fraction = 0.0L) {
  const ld T = s.sample_time, J = s.plant.inertia, K = s.plant.torque_constant;
  const ld Jn = s.controller.nominal_inertia, Kn = s.controller.nominal_torque_constant;
  const ld g = s.controller.dob_bandwidth, kp = s.controller.kp, kd = s.controller.kd;
  const ld Fc = s.plant.disturbance.friction.coulomb, vs = s.plant.disturbance.friction.coulomb_velocity;
  const ld b = s.plant.disturbance.friction.viscous;
  const auto& ref = s.controller.reference;
  const std::int64_t n = s.samples();
  const ld pi = std::numbers::pi_v<ld>;
  Truth out;
  ld q = s.plant.initial_position, v = s.plant.initial_velocity;
  ld e_prev = 0, v_prev = 0, tau_hat = 0, i_prev = 0;
  std::vector<ld> cmd;
  auto accel = [&](ld vel, ld current, ld load) {
    return (K * current - load - Fc * std::tanh(vel / vs) - b * vel) / J;
  };
  // One classical RK4 step of (q, v) over dt.
  auto rk4 = [&](ld& qq, ld& vv, ld dt, ld current, ld load) {
    const ld k1q = vv, k1v = accel(vv, current, load);
    const ld k2q = vv + dt / 2 * k1v, k2v = accel(k2q, current, load);
    const ld k3q = vv + dt / 2 * k2v, k3v = accel(k3q, current, load);
    const ld k4q = vv + dt * k3v, k4v = accel(k4q, current, load);
    qq += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    vv += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  };
  // Adaptive step doubling with Richardson extrapolation (a method different from core's):
  // at least `steps` steps per piece; a step is accepted when one step and two half steps agree
  // to ~1e-15 in q and v (relative to max(1, |.|)).
  auto integrate = [&](ld h, int steps, ld current, ld load) {
    const ld h_max = h / steps;
    ld t = 0, dt = h_max;
    while (t < h) {
      if (t + dt > h) dt = h - t;
      ld q1 = q, v1 = v, q2 = q, v2 = v;
      rk4(q1, v1, dt, current, load);
      rk4(q2, v2, dt / 2, current, load);
      rk4(q2, v2, dt / 2, current, load);
      const ld err = std::max(std::abs(q2 - q1) / std::max(1.0L, std::abs(q2)),
                              std::abs(v2 - v1) * T / std::max(1.0L, std::abs(q2)));
      if (err > 1e-15L && dt > h * 1e-9L) {
        dt /= 2;
        continue;
      }
      q = q2 + (q2 - q1) / 15;
      v = v2 + (v2 - v1) / 15;
      t += dt;
      if (err < 1e-17L) dt = std::min(h_max, dt * 2);
    }
  };
  for (std::int64_t k = 0; k < n; ++k) {
    out.q.push_back(q);
    if (!std::isfinite(static_cast<double>(q)) || std::abs(q) > s.divergence_bound) break;
    const ld t = static_cast<ld>(k) * T;
    ld q_ref = 0;
    if (ref.type == ReferenceType::step) q_ref = t >= static_cast<ld>(ref.time) - T * 1e-9L ? ref.amplitude : 0.0;
    if (ref.type == ReferenceType::sine) q_ref = ref.amplitude * std::sin(2 * pi * ref.frequency * t);
    const ld e = q_ref - q;
    const ld qdd = kp * e + kd * (e - e_prev) / T;
    switch (s.controller.dob_variant) {
      case DobVariant::paper: tau_hat += g * Jn * (T * qdd - (v - v_prev)); break;
      case DobVariant::time_aligned:
        tau_hat = (tau_hat + g * T * (Kn * i_prev - Jn * (v - v_prev) / T)) / (1 + g * T);
        break;
      case DobVariant::off: tau_hat = 0; break;
    }
    const ld current = (Jn * qdd + tau_hat) / Kn;
    e_prev = e;
    v_prev = v;
    i_prev = current;
    cmd.push_back(current);
    ld load = 0;
    for (const auto& st : s.plant.disturbance.load_steps) {
      if (static_cast<ld>(st.time) <= t + T * 1e-6L) load += st.torque;
    }
    auto command = [&](std::int64_t j) { return j >= 0 ? cmd[static_cast<std::size_t>(j)] : 0.0L; };
    if (fraction > 0) {
      const int m1 = std::max(1, static_cast<int>(std::lround(m * fraction)));
      const int m2 = std::max(1, m - m1);
      integrate(fraction * T, m1, command(k - delay_samples - 1), load);
      integrate((1 - fraction) * T, m2, command(k - delay_samples), load);
    } else {
      integrate(T, m, command(k - delay_samples), load);
    }
  }
  return out;
}

// Compares doblab::simulate with the reference: |Δq| ≤ abs_tol + rel_tol·|q| at every sample.
void expect_reproduces(const Scenario& s, int m, double abs_tol, double rel_tol, bool expect_diverge) {
  const SimulationResult r = simulate(s);
  const Truth t = reference_run(s, m, s.network.command_delay.samples + s.network.state_delay.samples,
                                s.network.command_delay.fraction + s.network.state_delay.fraction);
  EXPECT_EQ(r.diverged, expect_diverge) << s.name;
  ASSERT_EQ(r.samples.size(), t.q.size()) << s.name << ": divergence detected at a different sample";
  double worst = 0.0;
  std::size_t at = 0;
  for (std::size_t k = 0; k < t.q.size(); ++k) {
    const double q = r.samples[k].plant.q;
    const double err = std::abs(static_cast<double>(t.q[k] - static_cast<ld>(q)));
    const double allowed = abs_tol + rel_tol * std::abs(q);
    if (err / allowed > worst) {
      worst = err / allowed;
      at = k;
    }
  }
  EXPECT_LE(worst, 1.0) << s.name << ": worst at k=" << at << " q=" << r.samples[at].plant.q
                        << " truth=" << static_cast<double>(t.q[at]);
}

}  // namespace

TEST(SimulatorIndependent, PaperScenariosWithFrictionWithin1e6) {
  for (const char* name : {"fig6_regulation.yaml", "fig6_tracking.yaml", "fig6_regulation_alpha005.yaml",
                           "fig6_regulation_g15000.yaml"}) {
    expect_reproduces(test::paper_scenario(name), 4, 1e-6, 0.0, false);
    // docs/design.md §2 asks the plant for ≤ 1e-9 rad over 1 s with friction: pin that as well.
    expect_reproduces(test::paper_scenario(name), 4, 1e-9, 0.0, false);
  }
}

TEST(SimulatorIndependent, FrictionlessScenariosWithin1e8) {
  expect_reproduces(test::paper_scenario("fig5.yaml"), 4, 1e-8, 0.0, false);
  expect_reproduces(test::paper_scenario("fig5_alpha001.yaml"), 4, 1e-8, 1e-9, false);
  for (const char* name : {"fig6_regulation.yaml", "fig6_tracking.yaml", "fig6_regulation_g15000.yaml"}) {
    // No Coulomb friction and no load, but keep the viscous term: exact ZoH vs fine RK4.
    expect_reproduces(test::paper_scenario(name, {"plant.disturbance.friction.coulomb=0"}), 16, 1e-8, 0.0, false);
  }
}

TEST(SimulatorIndependent, DivergingScenariosUpToDivergence) {
  // x = 2.2: the inner-loop pole −1.2 is outside the unit circle.
  expect_reproduces(test::paper_scenario("fig6_regulation_g22000.yaml"), 4, 1e-6, 1e-6, true);
  expect_reproduces(test::paper_scenario("fig6_regulation_g22000.yaml", {"plant.disturbance.friction.coulomb=0"}),
                    16, 1e-8, 1e-8, true);
  // α = 0.02 with the Fig. 6 gains: outside the stable α interval, the outer loop diverges.
  expect_reproduces(test::paper_scenario("fig6_regulation.yaml", {"controller.alpha=0.02", "duration=6"}), 4, 1e-6,
                    1e-6, true);
}

TEST(SimulatorIndependent, DelayedScenariosMatch) {
  expect_reproduces(test::paper_scenario("fig6_regulation.yaml", {"network.command_delay.samples=2"}), 4, 1e-6, 0.0,
                    false);
  expect_reproduces(test::paper_scenario("fig6_regulation.yaml", test::frictionless({"network.command_delay.fraction=0.3"})),
                    8, 1e-8, 0.0, false);
  expect_reproduces(test::paper_scenario("fig6_regulation.yaml", {"network.state_delay.samples=1",
                                                                  "network.command_delay.fraction=0.25"}),
                    4, 1e-6, 0.0, false);
}

TEST(SimulatorIndependent, TimeAlignedVariantMatches) {
  expect_reproduces(test::paper_scenario("fig6_regulation.yaml", {"controller.dob.variant=time_aligned"}), 4, 1e-6,
                    0.0, false);
}

// ---------------- delays ----------------

// A 1-sample command delay in simulated time is an explicit z⁻¹ between the controller and the
// plant: the same core blocks wired by hand with a one-sample buffer give the same run.
TEST(SimulatorDelay, OneSampleCommandDelayIsExplicitUnitDelay) {
  for (const auto& over : {std::vector<std::string>{}, test::frictionless()}) {
    std::vector<std::string> o = over;
    o.push_back("network.command_delay.samples=1");
    const Scenario s = test::paper_scenario("fig6_regulation.yaml", o);
    const SimulationResult r = simulate(s);
    ServoPlant plant(s.plant, s.sample_time);
    const ControllerConfig cc = ControllerConfig::from(s);
    ControllerState cs;
    PlantState x = plant.initial_state();
    double held = 0.0, held_before = 0.0;  // I[−1] = 0
    ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(s.samples()));
    for (std::int64_t k = 0; k < s.samples(); ++k) {
      ASSERT_EQ(r.samples[k].plant.q, x.q) << k;
      ASSERT_EQ(r.samples[k].plant.qdot, x.qdot) << k;
      // current_applied is the current held just before t_k: I[k−2] with a 1-sample delay.
      ASSERT_EQ(r.samples[k].plant.current_applied, held_before) << k;
      const ControllerOutput out = controller_step(cc, cs, k, x.q, x.qdot);
      ASSERT_EQ(r.samples[k].controller.current, out.current) << k;
      x = plant.advance(x, static_cast<double>(k) * s.sample_time, s.sample_time, held);  // z⁻¹
      held_before = held;
      held = out.current;
    }
    // And the delay matters: without it the run differs.
    const SimulationResult r0 = simulate(test::paper_scenario("fig6_regulation.yaml", over));
    EXPECT_GT(std::abs(r0.samples[100].plant.q - r.samples[100].plant.q), 1e-6);
  }
}

// State-path and command-path delays of the same length give the same loop (docs/design.md §2).
TEST(SimulatorDelay, StateDelayEqualsCommandDelay) {
  const SimulationResult a = simulate(test::paper_scenario("fig6_regulation.yaml", {"network.state_delay.samples=2"}));
  const SimulationResult b =
      simulate(test::paper_scenario("fig6_regulation.yaml", {"network.command_delay.samples=2"}));
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) ASSERT_EQ(a.samples[k].plant.q, b.samples[k].plant.q) << k;
}

// A fractional delay f·T_s splits the ZoH interval at f·T_s: on [t_k, t_k + f·T_s) the plant
// applies I[k−1], then I[k]. Exact double integrator: q += v·h + ½·a·h², v += a·h per piece.
TEST(SimulatorDelay, FractionalDelaySplitsZohIntervalExactly) {
  for (double f : {0.25, 0.5, 0.7}) {
    const Scenario s = test::paper_scenario(
        "fig5.yaml", {"network.command_delay.fraction=" + std::to_string(f), "duration=0.3"});
    const SimulationResult r = simulate(s);
    ASSERT_FALSE(r.diverged);
    const ld T = s.sample_time, c = static_cast<ld>(s.plant.torque_constant) / s.plant.inertia;
    ld q = 0, v = 0, prev = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      worst = std::max(worst, std::abs(static_cast<double>(q - static_cast<ld>(r.samples[k].plant.q))));
      worst = std::max(worst, std::abs(static_cast<double>(v - static_cast<ld>(r.samples[k].plant.qdot))) * 1e-3);
      ASSERT_EQ(r.samples[k].plant.current_applied, static_cast<double>(prev)) << k;
      const ld now = r.samples[k].controller.current;
      const ld h1 = f * T, h2 = (1 - static_cast<ld>(f)) * T;
      q += v * h1 + 0.5L * c * prev * h1 * h1;
      v += c * prev * h1;
      q += v * h2 + 0.5L * c * now * h2 * h2;
      v += c * now * h2;
      prev = now;
    }
    EXPECT_LE(worst, 1e-12) << "f=" << f;
  }
}

// ---------------- behaviour (the paper's claims), through the real CLI ----------------
namespace {

nlohmann::json simulate_cli(const std::string& config, const std::vector<std::string>& sets = {}) {
  test::TempDir dir;
  std::string cmd = test::doblab_bin() + " simulate " + test::paper(config) + " --out " + dir.str();
  for (const auto& s : sets) cmd += " --set '" + s + "'";
  const auto res = test::run_command(cmd);
  EXPECT_EQ(res.exit_code, 0) << res.output;
  nlohmann::json j = nlohmann::json::parse(test::read_text(dir.str() + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir.path / "trajectory.csv"));
  return j;
}

}  // namespace

TEST(SimulatorBehaviour, XAboveTwoDivergesAndSummarySaysSo) {
  const auto j = simulate_cli("fig6_regulation_g22000.yaml");
  EXPECT_TRUE(j.at("diverged").get<bool>());
  ASSERT_TRUE(j.at("t_diverge").is_number());
  EXPECT_LT(j.at("t_diverge").get<double>(), 0.05);  // the inner-loop mode grows 1.2× per sample
  EXPECT_GT(j.at("max_abs_q").get<double>(), 1e3);
  EXPECT_LT(j.at("samples").get<std::int64_t>(), 10000);
  for (const char* key : {"rms_error", "max_abs_q", "max_abs_current", "overshoot_pct", "settling_time_2pct",
                          "diverged", "t_diverge", "samples"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

TEST(SimulatorBehaviour, XBetweenOneAndTwoAlternatingCurrentStablePosition) {
  const auto j = simulate_cli("fig6_regulation_g15000.yaml");
  EXPECT_FALSE(j.at("diverged").get<bool>());
  EXPECT_TRUE(j.at("t_diverge").is_null());
  EXPECT_EQ(j.at("samples").get<std::int64_t>(), 10000);
  EXPECT_LT(j.at("max_abs_q").get<double>(), 1.5);
  // The current rings with the inner-loop pole 1 − x = −0.5: its increments alternate in sign.
  const Scenario s = test::paper_scenario("fig6_regulation_g15000.yaml");
  const SimulationResult r = simulate(s);
  ASSERT_FALSE(r.diverged);
  int alternations = 0;
  for (std::size_t k = 1; k + 1 < 12; ++k) {
    const double d0 = r.samples[k].controller.current - r.samples[k - 1].controller.current;
    const double d1 = r.samples[k + 1].controller.current - r.samples[k].controller.current;
    if (d0 * d1 < 0) ++alternations;
  }
  EXPECT_EQ(alternations, 10);
  // Same after the load step at 0.5 s (sample 5000).
  alternations = 0;
  for (std::size_t k = 5001; k < 5011; ++k) {
    const double d0 = r.samples[k].controller.current - r.samples[k - 1].controller.current;
    const double d1 = r.samples[k + 1].controller.current - r.samples[k].controller.current;
    if (d0 * d1 < 0) ++alternations;
  }
  EXPECT_EQ(alternations, 10);
  // With x = 0.1 the current does not ring.
  const SimulationResult smooth = simulate(test::paper_scenario("fig6_regulation.yaml"));
  alternations = 0;
  for (std::size_t k = 5001; k < 5011; ++k) {
    const double d0 = smooth.samples[k].controller.current - smooth.samples[k - 1].controller.current;
    const double d1 = smooth.samples[k + 1].controller.current - smooth.samples[k].controller.current;
    if (d0 * d1 < 0) ++alternations;
  }
  EXPECT_EQ(alternations, 0);
  EXPECT_NEAR(r.samples.back().plant.q, 1.0, 0.02);
}

TEST(SimulatorBehaviour, AlphaPoint02DivergesWithFig6Gains) {
  const auto j = simulate_cli("fig6_regulation.yaml", {"controller.alpha=0.02", "duration=6"});
  EXPECT_TRUE(j.at("diverged").get<bool>());
  EXPECT_TRUE(j.at("t_diverge").is_number());
}

TEST(SimulatorBehaviour, AlphaOneSettles) {
  const auto j = simulate_cli("fig6_regulation.yaml");
  EXPECT_FALSE(j.at("diverged").get<bool>());
  ASSERT_TRUE(j.at("settling_time_2pct").is_number());
  EXPECT_LT(j.at("settling_time_2pct").get<double>(), 0.5);
  EXPECT_LT(j.at("max_abs_q").get<double>(), 1.5);  // ζ ≈ 0.4 PD: ~37 % overshoot
  const SimulationResult r = simulate(test::paper_scenario("fig6_regulation.yaml"));
  EXPECT_NEAR(r.samples.back().plant.q, 1.0, 1e-3);  // the DOb rejects load and friction
}

TEST(Simulator, RecordFalseKeepsSummary) {
  const Scenario s = test::paper_scenario("fig6_regulation_g22000.yaml");
  const SimulationResult a = simulate(s, true), b = simulate(s, false);
  EXPECT_TRUE(b.samples.empty());
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.t_diverge, b.t_diverge);
}
