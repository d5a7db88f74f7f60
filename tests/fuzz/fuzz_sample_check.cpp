// libFuzzer target: loop-sample validation (core/loop/sample_check.hpp) against its own contract: a
// sample is accepted only if it is on this axis, finite, within the physical bounds, inside
// [0, horizon) and in the valid k window; otherwise the reason given is the first rule it breaks.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/loop/sample_check.hpp"

namespace {
struct Input {
  std::uint32_t axis = 0, expected_axis = 0;
  std::int64_t k = 0, last = 0, newest = 0, horizon = 0;
  double a = 0.0, b = 0.0;
};
#define REQUIRE(c)              \
  do {                          \
    if (!(c)) __builtin_trap(); \
  } while (0)
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in;
  unsigned char buf[sizeof(std::uint32_t) * 2 + sizeof(std::int64_t) * 4 + sizeof(double) * 2] = {};
  std::memcpy(buf, data, size < sizeof buf ? size : sizeof buf);
  std::size_t o = 0;
  auto take = [&](auto& v) {
    std::memcpy(&v, buf + o, sizeof v);
    o += sizeof v;
  };
  take(in.axis), take(in.expected_axis), take(in.k), take(in.last), take(in.newest), take(in.horizon);
  take(in.a), take(in.b);
  if (size > sizeof buf && (data[sizeof buf] & 1)) in.expected_axis = in.axis;  // reach the later rules
  if (size > sizeof buf && (data[sizeof buf] & 2)) in.horizon = doblab::kNoHorizon;

  using doblab::Rejection;
  const bool outside = in.k < 0 || in.k >= in.horizon;
  const Rejection c = doblab::check_command(in.axis, in.expected_axis, in.k, in.a, in.last, in.newest, in.horizon);
  if (in.axis != in.expected_axis) {
    REQUIRE(c == Rejection::wrong_axis);
  } else if (!std::isfinite(in.a)) {
    REQUIRE(c == Rejection::non_finite);
  } else if (std::abs(in.a) > doblab::kAbsurdCurrent) {
    REQUIRE(c == Rejection::absurd);
  } else if (outside) {
    REQUIRE(c == Rejection::horizon);
  } else if (in.k > in.newest) {
    REQUIRE(c == Rejection::future);
  } else if (in.k <= in.last) {
    REQUIRE(c == Rejection::stale);
  } else {
    REQUIRE(c == Rejection::none);
  }
  const Rejection s = doblab::check_state(in.axis, in.expected_axis, in.k, in.a, in.b, in.last, in.horizon);
  const Rejection content = doblab::check_state_content(in.axis, in.expected_axis, in.k, in.a, in.b, in.horizon);
  REQUIRE(content == s || (content == Rejection::none && s == Rejection::stale));
  if (s == Rejection::none) {
    REQUIRE(in.axis == in.expected_axis && std::isfinite(in.a) && std::isfinite(in.b));
    REQUIRE(std::abs(in.a) <= doblab::kAbsurdPosition && std::abs(in.b) <= doblab::kAbsurdPosition);
    REQUIRE(!outside && in.k > in.last);
  }
  doblab::RejectionCounts counts;
  counts.add(c);
  counts.add(s);
  REQUIRE(counts.total() == (c != Rejection::none) + (s != Rejection::none));
  REQUIRE(counts.of(c) >= 1 && counts.of(s) >= 1);
  REQUIRE(std::strcmp(doblab::to_string(c), "?") != 0 && std::strcmp(doblab::to_string(s), "?") != 0);
  return 0;
}
