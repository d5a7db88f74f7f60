#include "core/runtime/miss_rate_watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace doblab::runtime {

MissRateWatch::MissRateWatch(const Scenario& s)
    : active_(s.mode == TimingMode::realtime),
      ts_(s.sample_time),
      bandwidth_(s.controller.dob_bandwidth),
      x_(s.x()),
      window_(std::max<std::int64_t>(1000, std::llround(0.1 / s.sample_time))) {}

namespace {

double slower_factor(double rate) {
  for (const double f : {2.0, 5.0}) {
    if (rate / f <= MissRateWatch::kThreshold) return f;
  }
  return 10.0;
}

std::string suggestion(double ts, double bandwidth, double x, double factor) {
  char line[200];
  std::snprintf(line, sizeof line, "try --set sample_time=%g --set controller.dob.bandwidth=%g (x = alpha*g*T_s kept at %.4g)",
                ts * factor, bandwidth / factor, x);
  return line;
}

}  // namespace

std::string slower_rate_suggestion(const Scenario& s, double miss_rate) {
  return suggestion(s.sample_time, s.controller.dob_bandwidth, s.x(), slower_factor(miss_rate));
}

void MissRateWatch::add(bool missed) {
  if (!active_) return;
  ++seen_;
  missed_ += missed ? 1 : 0;
  if (seen_ < window_) return;
  const double rate = static_cast<double>(missed_) / static_cast<double>(seen_);
  const double factor = slower_factor(rate);
  if (rate > kThreshold && factor > said_factor_) {
    said_factor_ = factor;
    char line[200];
    std::snprintf(line, sizeof line,
                  "%.1f %% of the last %lld samples missed their deadline (over 1 %%): this host does not hold T_s = %g s; ",
                  100.0 * rate, static_cast<long long>(seen_), ts_);
    pending_ = std::string(line).append(suggestion(ts_, bandwidth_, x_, factor));
  }
  seen_ = missed_ = 0;
}

std::optional<std::string> MissRateWatch::take_warning() {
  std::optional<std::string> w = std::move(pending_);
  pending_.reset();
  return w;
}

}  // namespace doblab::runtime
