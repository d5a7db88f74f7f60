// Peak-memory checks of the unit tests (not a test file itself): this process's peak resident
// memory since a reset, for bounded-memory readers (resume, events.jsonl).
#pragma once

#include <fstream>
#include <string>

#if !defined(DOBLAB_ASAN)
#if defined(__SANITIZE_ADDRESS__)
#define DOBLAB_ASAN 1  // the resident set holds ASan's quarantine and shadow memory: skip such checks
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DOBLAB_ASAN 1
#endif
#endif
#endif

namespace doblab::test {

// Linux ≥ 4.0: clear_refs 5 sets VmHWM back to the current resident set.
inline bool reset_peak_memory() { return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5"); }

// VmHWM (KiB) since the last reset_peak_memory(); −1 when unknown.
inline long peak_memory_kib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

}  // namespace doblab::test
