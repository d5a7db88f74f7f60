// The values of the last N sample indices k, without allocation on the sample-time path: slot
// k mod N holds (k, value); a lookup of an older k that its slot has since been reused for fails.
// Used for idempotent resends (best-effort lockstep) and duplicate detection.
#pragma once

#include <array>
#include <climits>
#include <cstdint>
#include <optional>

namespace doblab {

template <class T, std::size_t N = 128>
class RecentWindow {
 public:
  void put(std::int64_t k, const T& value) {
    if (k < 0) return;
    Slot& s = slots_[index(k)];
    s.k = k;
    s.value = value;
  }
  // Negative k is never stored, so no sentinel can match an empty slot.
  const T* find(std::int64_t k) const {
    if (k < 0) return nullptr;
    const Slot& s = slots_[index(k)];
    return s.k == k ? &s.value : nullptr;
  }

 private:
  static constexpr std::int64_t kEmpty = INT64_MIN;
  struct Slot {
    std::int64_t k = kEmpty;
    T value{};
  };
  static std::size_t index(std::int64_t k) { return static_cast<std::size_t>(k < 0 ? -k : k) % N; }
  std::array<Slot, N> slots_{};
};

}  // namespace doblab
