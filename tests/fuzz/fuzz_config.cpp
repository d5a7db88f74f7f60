// libFuzzer target: the scenario loader on arbitrary text. Any outcome but a Scenario or a
// ConfigError — another exception, a crash, a sanitizer report, a hang — is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/scenario/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const doblab::Scenario s = doblab::load_scenario_from_string(text, "fuzz.yaml");
    // An accepted scenario is inside the documented bounds.
    if (!(s.samples() >= 1 && s.samples() <= 100'000'000)) __builtin_trap();
    if (s.plant.substeps < 1 || s.plant.substeps > 32) __builtin_trap();
  } catch (const doblab::ConfigError&) {
  }
  return 0;
}
