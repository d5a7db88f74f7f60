// The values of the last N sample indices k, without allocation on the sample-time path: slot
// k mod N holds (k, value); a lookup of an older k that its slot has since been reused for fails.
// Used for idempotent resends (best-effort lockstep) and duplicate detection.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace doblab {

template <class T, std::size_t N = 128>
class RecentWindow {
 public:
  void put(std::int64_t k, const T& value) {
    Slot& s = slots_[index(k)];
    s.k = k;
    s.value = value;
  }
  const T* find(std::int64_t k) const {
    const Slot& s = slots_[index(k)];
    return s.k == k ? &s.value : nullptr;
  }

 private:
  struct Slot {
    std::int64_t k = -1;
    T value{};
  };
  static std::size_t index(std::int64_t k) { return static_cast<std::size_t>(k < 0 ? -k : k) % N; }
  std::array<Slot, N> slots_{};
};

}  // namespace doblab
