// Plant watchdog (docs/design.md §3): after `limit` consecutive intervals without a valid command the
// plant goes to the safe state (zero current); the first valid command afterwards recovers it.
// The same rule in lockstep and realtime; intervals in which no command was due are not counted.
#pragma once

#include <cstdint>

namespace doblab::runtime {

class Watchdog {
 public:
  enum class Change { none, tripped, recovered };

  explicit Watchdog(int limit) : limit_(limit < 1 ? 1 : limit) {}

  // One interval: `valid` = a valid command arrived for it (applied, or discarded as late).
  Change update(bool valid) {
    if (valid) {
      missing_ = 0;
      if (!tripped_) return Change::none;
      tripped_ = false;
      ++recoveries_;
      return Change::recovered;
    }
    ++missing_;
    if (tripped_ || missing_ < limit_) return Change::none;
    tripped_ = true;
    ++trips_;
    return Change::tripped;
  }

  bool tripped() const { return tripped_; }
  int missing() const { return missing_; }
  std::int64_t trips() const { return trips_; }
  std::int64_t recoveries() const { return recoveries_; }

 private:
  int limit_;
  int missing_ = 0;
  bool tripped_ = false;
  std::int64_t trips_ = 0;
  std::int64_t recoveries_ = 0;
};

}  // namespace doblab::runtime
