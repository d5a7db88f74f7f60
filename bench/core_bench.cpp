// Core micro-benchmarks: plant step (with and without friction), controller step, whole simulate
// (samples/s as a counter, record = false), one full analysis. Run: ./doblab_microbench
#include <benchmark/benchmark.h>

#include <string>

#include "core/analysis/analyzer.hpp"
#include "core/scenario/config.hpp"
#include "core/loop/controller.hpp"
#include "core/model/servo_plant.hpp"
#include "core/runtime/simulator.hpp"

using namespace doblab;

namespace {

Scenario fig6(bool friction) {
  std::vector<std::string> o;
  if (!friction) {
    o = {"plant.disturbance.friction.coulomb=0", "plant.disturbance.friction.viscous=0"};
  }
  // The Fig. 6 regulation case (config/paper/fig6_regulation.yaml), inline so that the benchmark
  // needs no source tree.
  static const char* kFig6 = R"(
name: fig6-regulation
duration: 1.0
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
  disturbance:
    load_steps: [{time: 0.5, torque: 0.2}]
    friction: {coulomb: 0.05, coulomb_velocity: 0.01, viscous: 0.002}
controller:
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 1000.0, variant: paper}
  pd: {kp: 1000.0, kd: 25.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
)";
  return load_scenario_from_string(kFig6, "fig6_regulation (bench)", o);
}

void BM_PlantStep(benchmark::State& st, bool friction) {
  const Scenario s = fig6(friction);
  const ServoPlant plant(s.plant, s.sample_time);
  PlantState x = plant.initial_state();
  std::int64_t k = 0;
  for (auto _ : st) {
    // A current that makes q̇ cross zero now and then (the expensive case for friction).
    const double i = (k & 1023) < 512 ? 0.3 : -0.3;
    x = plant.advance(x, static_cast<double>(k) * s.sample_time, s.sample_time, i);
    benchmark::DoNotOptimize(x);
    ++k;
  }
  st.counters["steps/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}

void BM_ControllerStep(benchmark::State& st) {
  const Scenario s = fig6(true);
  const ControllerConfig cc = ControllerConfig::from(s);
  ControllerState cs;
  std::int64_t k = 0;
  double q = 0.0;
  for (auto _ : st) {
    const ControllerOutput out = controller_step(cc, cs, k, q, 0.1);
    q += 1e-6 * out.current;
    benchmark::DoNotOptimize(out);
    ++k;
  }
  st.counters["steps/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}

void BM_Simulate(benchmark::State& st, bool friction) {
  const Scenario s = fig6(friction);
  std::int64_t samples = 0;
  for (auto _ : st) {
    const SimulationResult r = simulate(s, false);
    benchmark::DoNotOptimize(r.diverged);
    samples += s.samples();
  }
  st.counters["samples/s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}

// The whole `doblab analyze` computation (inner, outer, continuous, intervals) of a scenario,
// without and with a 1.5-sample loop delay.
void BM_Analyze(benchmark::State& st, double delay_samples) {
  const double whole = static_cast<double>(static_cast<int>(delay_samples));
  Scenario a = fig6(false);
  a.network.command_delay.samples = static_cast<int>(whole);
  a.network.command_delay.fraction = delay_samples - whole;
  for (auto _ : st) {
    const analysis::AnalysisResult r = analysis::analyze(a);
    benchmark::DoNotOptimize(&r);
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_Analyze, fig6_no_delay, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Analyze, fig6_delay_1_5, 1.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlantStep, frictionless, false);
BENCHMARK_CAPTURE(BM_PlantStep, friction, true);
BENCHMARK(BM_ControllerStep);
BENCHMARK_CAPTURE(BM_Simulate, fig6_frictionless, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, fig6_friction, true)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
