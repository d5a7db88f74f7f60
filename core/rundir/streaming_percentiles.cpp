#include "core/rundir/streaming_percentiles.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace doblab {
namespace {

constexpr int kDropBits = 52 - StreamingPercentiles::kMantissaBits;

// IEEE-754 bits mapped so that unsigned order is numeric order (negative values reversed).
std::uint64_t ordered_bits(double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return (u >> 63) ? ~u : u | (std::uint64_t{1} << 63);
}

double from_ordered(std::uint64_t o) {
  const std::uint64_t u = (o >> 63) ? o & ~(std::uint64_t{1} << 63) : ~o;
  double v = 0.0;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

// Midpoint of the bucket `key` (all values whose ordered bits share the top bits).
double bucket_mid(std::uint64_t key) {
  const std::uint64_t lo = key << kDropBits;
  const std::uint64_t hi = lo | ((std::uint64_t{1} << kDropBits) - 1);
  return 0.5 * (from_ordered(lo) + from_ordered(hi));
}

}  // namespace

void StreamingPercentiles::bucket(double v) { ++buckets_[ordered_bits(v) >> kDropBits]; }

// The kept values join a copy of the histogram here, not in add(): add() stays one map
// increment (it runs in the plant's realtime loop), never a rebucketing of kExact values.
std::map<std::uint64_t, std::int64_t> StreamingPercentiles::all_buckets() const {
  std::map<std::uint64_t, std::int64_t> all = buckets_;
  for (double x : exact_) ++all[ordered_bits(x) >> kDropBits];
  return all;
}

void StreamingPercentiles::add(double v) {
  if (count_ == 0) {
    min_ = max_ = v;
  } else {
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
  }
  ++count_;
  sum_ += v;
  if (!histogram_) {
    if (exact_.size() < kExact) {
      if (exact_.empty()) exact_.reserve(kExact);  // one allocation, no reallocation later
      exact_.push_back(v);
      return;
    }
    histogram_ = true;  // full: the kept values and the histogram together hold everything
  }
  bucket(v);
}

Percentiles StreamingPercentiles::result() const {
  if (!histogram_) return percentiles(exact_);
  Percentiles p;
  p.count = count_;
  p.max = max_;
  p.mean = sum_ / static_cast<double>(count_);
  // nearest rank: the ceil(q·n)-th smallest value (1-based), as percentiles()
  const std::map<std::uint64_t, std::int64_t> all = all_buckets();
  const auto at_rank = [this, &all](double q) {
    auto rank = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_)));
    rank = std::clamp<std::int64_t>(rank, 1, count_);
    std::int64_t seen = 0;
    for (const auto& [key, n] : all) {
      seen += n;
      if (seen >= rank) return std::clamp(bucket_mid(key), min_, max_);
    }
    return max_;
  };
  p.p50 = at_rank(0.50);
  p.p90 = at_rank(0.90);
  p.p99 = at_rank(0.99);
  p.p999 = at_rank(0.999);
  return p;
}

nlohmann::json percentiles_json(const Percentiles& p) {
  return nlohmann::json{{"count", p.count}, {"p50", p.p50}, {"p90", p.p90}, {"p99", p.p99},
                        {"p99_9", p.p999}, {"max", p.max},  {"mean", p.mean}};
}

}  // namespace doblab
