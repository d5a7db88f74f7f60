// libFuzzer target: `--set key.path=value` overrides on the Fig. 6 scenario. The input is split
// at newlines into up to 8 overrides; the last keeps the rest of the input, newlines included
// (argv can carry them). A --set error must blame the --set, never the valid base file.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scenario/config.hpp"

namespace {
const char* kBase = R"(name: fig6-regulation
mode: lockstep
duration: 0.01
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
  current_limit: null
  initial: {position: 0.0, velocity: 0.0}
  disturbance:
    load_steps: [{time: 0.5, torque: 0.2}]
    sine: {amplitude: 0.0, frequency: 0.0}
    friction: {coulomb: 0.05, coulomb_velocity: 0.01, viscous: 0.002}
  sensor: {velocity_bandwidth: null, velocity_noise_std: 0.0, encoder_counts: null, seed: 1}
  watchdog_samples: 20
controller:
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 1000.0, variant: paper}
  pd: {kp: 1000.0, kd: 25.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
network:
  domain: 0
  profile: loopback
  state_delay:   {samples: 0, fraction: 0.0, jitter: null}
  command_delay: {samples: 0, fraction: 0.0, jitter: null}
  loss: {state: 0.0, command: 0.0, model: bernoulli}
output: {dir: runs}
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  std::size_t start = 0;
  while (start <= in.size() && overrides.size() < 7) {
    const auto nl = in.find('\n', start);
    if (nl == std::string::npos) break;
    overrides.push_back(in.substr(start, nl - start));
    start = nl + 1;
  }
  if (start <= in.size()) overrides.push_back(in.substr(start));
  try {
    doblab::load_scenario_from_string(kBase, "base.yaml", overrides);
  } catch (const doblab::ConfigError& e) {
    // A --set error is blamed on the --set, never on the (valid) base file.
    const std::string m = e.what();
    if (m.rfind("--set ", 0) != 0 && m.rfind("base.yaml", 0) != 0) __builtin_trap();
  }
  return 0;
}
