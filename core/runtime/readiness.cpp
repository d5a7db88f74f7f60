#include "core/runtime/readiness.hpp"

#include <algorithm>

namespace doblab::runtime {

namespace {

const ReadinessCondition* first_unmet(const std::vector<ReadinessCondition>& conditions) {
  for (const auto& c : conditions) {
    if (!c.holds()) return &c;
  }
  return nullptr;
}

}  // namespace

std::optional<std::string> await_readiness(const std::vector<ReadinessCondition>& conditions, std::int64_t timeout_ns,
                                           Clock& clock, const std::function<void()>& refresh,
                                           std::int64_t poll_ns) {
  const std::int64_t end = clock.now_ns() + timeout_ns;
  while (true) {
    if (refresh) refresh();
    const ReadinessCondition* unmet = first_unmet(conditions);
    if (!unmet) return std::nullopt;
    const std::int64_t now = clock.now_ns();
    if (now >= end || clock.stop_requested()) return unmet->unmet;
    clock.sleep_until_ns(std::min(end, now + poll_ns));
  }
}

std::optional<std::string> await_readiness_in_order(const std::vector<ReadinessCondition>& conditions,
                                                    std::int64_t timeout_ns, Clock& clock, std::int64_t poll_ns) {
  for (const auto& c : conditions) {
    if (auto unmet = await_readiness({c}, timeout_ns, clock, {}, poll_ns)) return unmet;
  }
  return std::nullopt;
}

}  // namespace doblab::runtime
