// Nearest-rank percentiles (metrics.hpp Percentiles) of a stream of values in bounded memory:
//   the first kExact values are kept, and while count ≤ kExact result() is exactly
//   percentiles() of them;
//   beyond, every value goes to a log-linear histogram: buckets of 2^-kMantissaBits relative
//   width (the value's sign, exponent and first kMantissaBits mantissa bits), so a percentile is
//   the midpoint of the bucket holding its rank, within 2^-(kMantissaBits+1) relative of the
//   exact one, clamped to [min, max]; count, max and the mean (a running sum) stay exact.
// Memory: ≤ kExact doubles plus one map entry per bucket that occurs (a few thousand for
// timing values spanning µs to s). add() is O(log buckets) and allocates only once for the kept
// values (it runs in the plant's realtime loop); the kept values join the histogram in result().
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/rundir/metrics.hpp"

namespace doblab {

class StreamingPercentiles {
 public:
  static constexpr std::size_t kExact = std::size_t{1} << 16;
  static constexpr int kMantissaBits = 10;

  void add(double v);
  std::int64_t count() const { return count_; }
  Percentiles result() const;

 private:
  void bucket(double v);
  std::map<std::uint64_t, std::int64_t> all_buckets() const;  // the histogram with the kept values
  std::vector<double> exact_;
  bool histogram_ = false;
  std::map<std::uint64_t, std::int64_t> buckets_;  // order-preserving key -> count
  std::int64_t count_ = 0;
  double sum_ = 0.0, min_ = 0.0, max_ = 0.0;
};

// {count, p50, p90, p99, p99_9, max, mean}: a latency or period figure in summary.json and the
// nodes' end records.
nlohmann::json percentiles_json(const Percentiles& p);

}  // namespace doblab
