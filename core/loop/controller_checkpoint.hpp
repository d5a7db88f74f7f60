// The controller's memory as a checkpoint (docs/design.md §8, warm restart): the state of the PD, the
// DOb and the velocity filter after answering state k, as plain doubles — carried bit for bit
// (CDR doubles on doblab/checkpoint, the 64-bit patterns in hex in the launcher's file), so
// a warm-restarted controller continues exactly as the one that crashed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/loop/controller.hpp"

namespace doblab {

struct ControllerCheckpoint {
  std::int64_t k = -1;  // the last state answered
  ControllerState state;
};

std::vector<double> checkpoint_values(const ControllerState& s);
// nullopt if `values` does not have the expected size or holds a non-finite number.
std::optional<ControllerState> state_from_values(const std::vector<double>& values);

// {"k": ..., "state": ["3ff0000000000000", ...]} and back; throws std::runtime_error naming the
// file on anything else.
std::string checkpoint_text(const ControllerCheckpoint& c);
ControllerCheckpoint checkpoint_from_text(const std::string& text, const std::string& shown);

}  // namespace doblab
