#include "core/loop/command_timeline.hpp"

#include <algorithm>
#include <cmath>

namespace doblab {

void CommandTimeline::add_delayed(std::int64_t k, double delay_samples, double current) {
  const double whole = std::floor(delay_samples);
  add_at(k, k + static_cast<std::int64_t>(whole), delay_samples - whole, current);
}

void CommandTimeline::add_at(std::int64_t k, std::int64_t interval, double fraction, double current) {
  Entry e{interval, fraction, k, current};
  auto before = [](const Entry& a, const Entry& b) {
    if (a.interval != b.interval) return a.interval < b.interval;
    if (a.fraction != b.fraction) return a.fraction < b.fraction;
    return a.k < b.k;
  };
  queue_.insert(std::upper_bound(queue_.begin(), queue_.end(), e, before), e);
}

void CommandTimeline::pieces(std::int64_t j, std::vector<ZohPiece>& out) {
  out.clear();
  out.push_back({0.0, held_});
  std::size_t used = 0;
  for (; used < queue_.size() && queue_[used].interval <= j; ++used) {
    const Entry& e = queue_[used];
    if (e.k < last_k_) {
      ++stale_;
      continue;
    }
    last_k_ = e.k;
    const double offset = e.interval < j ? 0.0 : e.fraction;
    if (offset == out.back().offset) {
      out.back().current = e.current;
    } else {
      out.push_back({offset, e.current});
    }
  }
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(used));
  held_ = out.back().current;
}

}  // namespace doblab
