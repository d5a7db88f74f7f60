// The bounded-memory recorders of a run: EnvelopeTracker against the
// whole-trajectory envelope_growth, StreamingPercentiles against percentiles(), RunMetrics fed row
// by row against hand-computed figures, and `doblab simulate`'s peak memory flat in the number of
// samples (a spawned child's VmHWM).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <signal.h>
#include <sys/wait.h>

#include <cmath>
#include <random>
#include <sstream>

#include "core/rundir/envelope_growth.hpp"
#include "core/rundir/metrics.hpp"
#include "core/rundir/streaming_percentiles.hpp"
#include "tests/unit/test_support.hpp"

extern char** environ;

using namespace doblab;

namespace {

std::vector<double> mode(std::size_t n, double r, double phi) {
  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) {
    e[k] = std::pow(r, double(k)) * std::cos(phi * double(k)) + 3.0 * std::pow(0.95, double(k));
  }
  return e;
}

EnvelopeGrowth tracked(const std::vector<double>& e, double phi) {
  EnvelopeTracker t(phi);
  for (double x : e) t.add(x);
  EXPECT_EQ(t.samples(), e.size());
  return t.result();
}

void expect_same(const EnvelopeGrowth& a, const EnvelopeGrowth& b) {
  ASSERT_EQ(a.rate.has_value(), b.rate.has_value());
  if (a.rate) {
    EXPECT_EQ(*a.rate, *b.rate);  // bit for bit: the same maxima and the same sums
  }
  EXPECT_EQ(a.classification, b.classification);
  EXPECT_EQ(a.window, b.window);
  EXPECT_EQ(a.fit_first, b.fit_first);
  EXPECT_EQ(a.fit_last, b.fit_last);
  EXPECT_EQ(a.windows_fitted, b.windows_fitted);
}

}  // namespace

TEST(EnvelopeTracker, EqualsTheWholeSignalFitWhileItKeepsEverySample) {
  for (std::size_t n : {std::size_t{50}, std::size_t{999}, std::size_t{20000}, EnvelopeTracker::kRawSamples}) {
    for (double phi : {0.0, 0.05, 0.003}) {
      const auto e = mode(n, 0.9995, phi);
      SCOPED_TRACE(std::to_string(n) + " samples, phi " + std::to_string(phi));
      expect_same(tracked(e, phi), envelope_growth(e, envelope_window(phi, n), n));
    }
  }
}

TEST(EnvelopeTracker, BeyondItsRawBufferTheWindowIsTheLongRunOneAndTheFitExact) {
  // 2 periods of φ = 0.05 are 252 samples ≤ kRawSamples/12: the window is the same for every
  // longer run, and only the window maxima are kept.
  const std::size_t n = 3 * EnvelopeTracker::kRawSamples + 77;
  const auto e = mode(n, 0.99999, 0.05);
  ASSERT_EQ(envelope_window(0.05, n), envelope_window(0.05, EnvelopeTracker::kRawSamples));
  const auto g = tracked(e, 0.05);
  expect_same(g, envelope_growth(e, envelope_window(0.05, n), n));
  EXPECT_EQ(g.window, 252);
  EXPECT_NEAR(*g.rate, std::log(0.99999), 2e-7);
}

TEST(EnvelopeTracker, MergedWindowsAreExactlyTheEnvelopeOfDoubledWindows) {
  // φ = 2 → window 8; kMaxWindows windows of 8 merge into windows of 16, then of 32.
  const std::size_t n = 8 * EnvelopeTracker::kMaxWindows * 2 + 1000;
  const auto e = mode(n, 0.999995, 2.0);
  ASSERT_EQ(envelope_window(2.0, n), 8);
  const auto g = tracked(e, 2.0);
  EXPECT_EQ(g.window, 32);
  expect_same(g, envelope_growth(e, 32, n));
  EXPECT_NEAR(*g.rate, std::log(0.999995), 1e-7);
  EXPECT_EQ(g.classification, "decaying");
}

TEST(StreamingPercentiles, ExactUpToItsBufferThenWithinHalfABucket) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(3.0, 1.5);
  StreamingPercentiles sp;
  std::vector<double> all;
  for (std::size_t i = 0; i < StreamingPercentiles::kExact; ++i) {
    const double v = (i % 5 == 0 ? -1.0 : 1.0) * dist(rng);
    sp.add(v);
    all.push_back(v);
  }
  Percentiles a = sp.result(), b = percentiles(all);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.p50, b.p50);
  EXPECT_EQ(a.p999, b.p999);
  EXPECT_EQ(a.max, b.max);
  EXPECT_EQ(a.mean, b.mean);
  for (int i = 0; i < 400000; ++i) {
    const double v = (i % 5 == 0 ? -1.0 : 1.0) * dist(rng);
    sp.add(v);
    all.push_back(v);
  }
  a = sp.result();
  b = percentiles(all);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.max, b.max);
  EXPECT_NEAR(a.mean, b.mean, 1e-9 * std::abs(b.mean) + 1e-9);
  const double rel = std::ldexp(1.0, -StreamingPercentiles::kMantissaBits);  // one bucket
  for (auto [x, y] : {std::pair{a.p50, b.p50}, {a.p90, b.p90}, {a.p99, b.p99}, {a.p999, b.p999}}) {
    EXPECT_NEAR(x, y, rel * std::abs(y)) << y;
    EXPECT_NE(x, 0.0);
  }
}

TEST(RunMetrics, RowByRowGivesTheStepFiguresAndBoundedState) {
  Scenario s;
  s.controller.reference.type = ReferenceType::step;
  s.controller.reference.amplitude = 2.0;
  s.controller.reference.time = 0.1;
  s.sample_time = 0.1;
  RunMetrics m(s);
  const std::vector<double> q{0.0, 0.0, 1.0, 2.5, 1.9, 2.03, 1.97, 2.01, 2.0, 2.0};
  double sq = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    TrajectoryRow r;
    r.k = static_cast<std::int64_t>(k);
    r.t = 0.1 * static_cast<double>(k);
    r.q_ref = r.t >= 0.1 ? 2.0 : 0.0;
    r.q = q[k];
    r.current = k == 3 ? -7.5 : 1.0;
    sq += (r.q_ref - r.q) * (r.q_ref - r.q);
    m.add(r);
  }
  EXPECT_EQ(m.samples(), 10);
  EXPECT_EQ(m.last().k, 9);
  const Summary sum = m.summary(false, std::nullopt);
  EXPECT_NEAR(*sum.overshoot_pct, 25.0, 1e-12);
  EXPECT_NEAR(*sum.settling_time_2pct, 0.4, 1e-12);
  EXPECT_NEAR(*sum.step_window_end, 0.9 + 0.1, 1e-12);  // the last row's t + T_s
  EXPECT_NEAR(sum.rms_error, std::sqrt(sq / 10), 1e-15);
  EXPECT_EQ(sum.max_abs_current, 7.5);
  EXPECT_EQ(sum.max_abs_q, 2.5);
  EXPECT_FALSE(m.summary(true, 0.5).overshoot_pct);  // diverged: no step figures
}

namespace {

// Peak resident memory (KiB) of `doblab simulate` on fig5 with `samples` samples: VmHWM of the
// child's own address space (/proc/PID/status), polled every 5 ms until it exits. (The child's
// ru_maxrss would not do: it includes the address space of this process, which the spawned child
// shares until its exec, ≈ 40 MB.)
long simulate_peak_kib(const std::string& out, long samples) {
  const std::string bin = test::doblab_bin();
  // T_s = 1 ms: duration = samples·T_s; 6 significant digits keep the CSV small
  const std::vector<std::string> args{bin,     "simulate", test::paper("fig5.yaml"), "--out", out, "--set",
                                      "duration=" + std::to_string(samples / 1000), "--set",
                                      "output.precision=6"};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, bin.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  const std::string status_path = "/proc/" + std::to_string(pid) + "/status";
  long peak = 0;
  int status = 0;
  for (int i = 0; i < 120 * 200; ++i) {  // ≤ 120 s
    if (::waitpid(pid, &status, WNOHANG) == pid) break;
    std::istringstream in(test::read_text(status_path));
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmHWM:", 0) == 0) peak = std::max(peak, std::stol(line.substr(6)));
    }
    ::usleep(5000);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
  return peak;
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define DOBLAB_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DOBLAB_ASAN 1
#endif
#endif

TEST(SimulateMemory, PeakMemoryDoesNotGrowWithTheNumberOfSamples) {
#ifdef DOBLAB_ASAN
  GTEST_SKIP() << "under ASan the resident set holds its quarantine and shadow memory, not the program's";
#endif
  ASSERT_EQ(test::paper_scenario("fig5.yaml").sample_time, 1e-3);
  test::TempDir dir;
  const long small = simulate_peak_kib(dir.str() + "/small", 100'000);
  const long large = simulate_peak_kib(dir.str() + "/large", 1'000'000);
  ASSERT_GT(small, 0);
  ASSERT_GT(large, 0);
  EXPECT_GT(std::filesystem::file_size(dir.str() + "/large/trajectory.csv"), 50'000'000u);
  // 9e5 more samples at the former 196 B each would be +170 MB; the bounded recorders (envelope
  // maxima, percentile buffers) allow a few MB.
  EXPECT_LT(large - small, 8 * 1024) << "max RSS " << small << " KiB at 1e5 samples, " << large << " KiB at 1e6";
  std::printf("simulate peak RSS (VmHWM): %ld KiB at 1e5 samples, %ld KiB at 1e6\n", small, large);
}
