// One link's delay in samples (docs/design.md §3): samples + fraction + jitter[k].
#pragma once

#include <optional>

namespace doblab {

enum class JitterDistribution { uniform, normal, exponential };

struct JitterParams {
  JitterDistribution distribution = JitterDistribution::uniform;
  double scale = 0.0;  // in samples: uniform width [0, scale), normal σ (truncated ±3σ), exp mean
};

struct DelayParams {
  int samples = 0;        // whole samples
  double fraction = 0.0;  // [0, 1) of a sample
  std::optional<JitterParams> jitter;
  double nominal_samples() const { return samples + fraction; }
};

}  // namespace doblab
