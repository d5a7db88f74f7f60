// envelope_growth + summarize: the observed envelope growth rate of the error of a simulate()
// run equals the predicted ln max|pole| on both sides of the Fig. 5 α boundaries, with 0, 1 and
// 0.5 samples of loop delay; and the classification follows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/dominant_mode.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/envelope_growth.hpp"
#include "core/rundir/metrics.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/simulator.hpp"

using namespace doblab;

namespace {

std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

Scenario fig5(double alpha, double delay, double seconds) {
  const double whole = std::floor(delay);
  return load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml",
                       {"controller.alpha=" + exact(alpha), "duration=" + exact(seconds),
                        "divergence_bound=1e12",
                        "network.command_delay.samples=" + std::to_string(static_cast<int>(whole)),
                        "network.command_delay.fraction=" + exact(delay - whole)});
}

}  // namespace

TEST(EnvelopeGrowth, SyntheticModesGiveTheirRate) {
  // e[k] = r^k·cos(φk) + a fast transient: rate ln r.
  for (double r : {0.999, 1.0005, 1.0}) {
    std::vector<double> e(20000);
    for (std::size_t k = 0; k < e.size(); ++k)
      e[k] = std::pow(r, double(k)) * std::cos(0.05 * double(k)) + 5.0 * std::pow(0.9, double(k));
    const auto g = envelope_growth(e, envelope_window(0.05, e.size()), e.size());
    ASSERT_TRUE(g.rate);
    EXPECT_NEAR(*g.rate, std::log(r), 5e-6) << r;
    EXPECT_EQ(g.classification, r < 1 ? "decaying" : r > 1 ? "growing" : "sustained") << r;
  }
  // An error that decays into rounding noise is decaying, the fit stops above the floor.
  std::vector<double> e(5000);
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = std::pow(0.98, double(k)) + 1e-17 * std::cos(double(k));
  const auto g = envelope_growth(e, 16, e.size());
  EXPECT_EQ(g.classification, "decaying");
  EXPECT_NEAR(*g.rate, std::log(0.98), 0.02 * std::abs(std::log(0.98)));
}

TEST(EnvelopeGrowth, ObservedRateIsLnMaxPoleAcrossTheFig5AlphaBoundaries) {
  for (double delay : {0.0, 1.0, 0.5}) {
    const Scenario base = fig5(1.0, delay, 1.0);
    const auto intervals = analysis::discrete_alpha_intervals(analysis::LoopParams::from(base));
    ASSERT_EQ(intervals.size(), 1u);
    ASSERT_TRUE(intervals[0].hi);
    struct Point {
      double alpha;
      const char* side;
    };
    const double lo = intervals[0].lo, hi = *intervals[0].hi;
    for (const Point& pt : {Point{lo * 0.95, "below lower"}, Point{lo * 1.05, "above lower"},
                            Point{hi * 0.95, "below upper"}, Point{hi * 1.01, "above upper"}}) {
      analysis::LoopParams p = analysis::LoopParams::from(base);
      p.alpha = pt.alpha;
      const double predicted = std::log(analysis::max_modulus(analysis::outer_poles(p)));
      // long enough for ≈ 14 e-folds of the dominant mode (the divergence bound is 1e12)
      const double samples = std::clamp(14.0 / std::abs(predicted), 2000.0, 150000.0);
      const Scenario s = fig5(pt.alpha, delay, samples * base.sample_time);
      const SimulationResult r = simulate(s);
      const Summary sum = summarize(s, trajectory_rows(r), r.diverged, r.t_diverge);
      ASSERT_TRUE(sum.observed.rate) << pt.side << " delay " << delay << " samples " << sum.samples << " window "
                                      << sum.observed.window << " diverged " << sum.diverged;
      ASSERT_TRUE(sum.predicted_growth_rate);
      EXPECT_NEAR(*sum.predicted_growth_rate, predicted, 1e-12);
      std::printf("[ info ] delay %.1f %-12s alpha %.6g: ln max|p| %+.6e, observed %+.6e (%.3f %%)\n", delay, pt.side,
                  pt.alpha, predicted, *sum.observed.rate, 100.0 * (*sum.observed.rate / predicted - 1.0));
      EXPECT_NEAR(*sum.observed.rate, predicted, 0.02 * std::abs(predicted))
          << "delay " << delay << ", α = " << pt.alpha << " (" << pt.side << ")";
      const bool stable = predicted < 0;
      EXPECT_EQ(sum.observed.classification, stable ? "decaying" : sum.diverged ? "diverged" : "growing") << pt.side;
      EXPECT_EQ(sum.predicted_class, stable ? "decaying" : "growing") << pt.side;
      const auto j = summary_json(sum);
      EXPECT_EQ(j["observed"]["classification"], sum.observed.classification);
      EXPECT_NEAR(j["predicted"]["growth_rate_per_sample"].get<double>(), predicted, 1e-12);
    }
  }
}

TEST(EnvelopeGrowth, DominantModeZetaOmegaAndTimeConstant) {
  const double ts = 1e-3;
  // s = −10 ± 100j  ⇒  p = e^{sT_s}: ζ = 10/√(10100), ω_n = √(10100), τ = 0.1 s
  const std::complex<double> s(-10.0, 100.0);
  const auto p = std::exp(s * ts);
  const auto m = analysis::dominant_mode({p, std::conj(p), {0.5, 0.0}}, ts);
  EXPECT_NEAR(m.omega_n, std::abs(s), 1e-9);
  EXPECT_NEAR(m.zeta, 10.0 / std::abs(s), 1e-12);
  EXPECT_NEAR(*m.time_constant, 0.1, 1e-12);
  EXPECT_NEAR(*m.samples_to_change(10.0), std::log(10.0) / (10.0 * ts), 1e-9);
  EXPECT_GT(m.pole.imag(), 0.0);
  // a negative real pole rings at Nyquist
  const auto n = analysis::dominant_mode({{-0.5, 0.0}}, ts);
  EXPECT_NEAR(n.omega_n, std::hypot(std::log(0.5), M_PI) / ts, 1e-9);
}

// Fig. 5 with g_DOb just past the x = 2 boundary: the DOb's pole near z = −1 grows, and the zero
// of G_P(z) at z = −1 nearly cancels it in q, so the error alone looks decaying (rate −0.0017);
// the current and τ̂ carry it at exactly ln max|p|. The run is growing: no overshoot, no settling.
TEST(EnvelopeGrowth, AModeHiddenFromTheErrorGrowsInTheCurrentAndTheEstimate) {
  struct Case {
    double bandwidth, seconds;
  };
  for (const Case c : {Case{2001, 1.0}, Case{2002, 0.3}, Case{2002, 0.6}}) {
    const Scenario s = load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml",
                                     {"controller.dob.bandwidth=" + exact(c.bandwidth), "duration=" + exact(c.seconds)});
    const SimulationResult r = simulate(s);
    const Summary sum = summarize(s, trajectory_rows(r), r.diverged, r.t_diverge);
    const std::string at = "g " + exact(c.bandwidth) + ", " + exact(c.seconds) + " s";
    ASSERT_FALSE(sum.diverged) << at;
    ASSERT_EQ(sum.observed_signals.size(), 3u);
    EXPECT_EQ(sum.observed_signals[0].signal, "error");
    EXPECT_EQ(sum.observed_signals[0].growth.classification, "decaying") << at;  // the hidden mode
    for (int i : {1, 2}) {
      const auto& g = sum.observed_signals[i].growth;
      EXPECT_EQ(g.classification, "growing") << at << " " << sum.observed_signals[i].signal;
      ASSERT_TRUE(g.rate);
      EXPECT_NEAR(*g.rate, *sum.predicted_growth_rate, 1e-3 * *sum.predicted_growth_rate) << at;
    }
    EXPECT_EQ(sum.predicted_class, "growing");
    EXPECT_EQ(sum.observed.classification, "growing") << at;
    EXPECT_TRUE(classes_agree(sum.observed.classification, sum.predicted_class));
    EXPECT_NE(sum.observed_signal, "error");
    EXPECT_NEAR(*sum.observed.rate, *sum.predicted_growth_rate, 1e-3 * *sum.predicted_growth_rate) << at;
    EXPECT_FALSE(sum.overshoot_pct) << at;
    EXPECT_FALSE(sum.settling_time_2pct) << at;
    EXPECT_NE(sum.step_metrics_withheld.find("growing"), std::string::npos);
    // summary.json and what the reports read back from it
    const auto j = summary_json(sum);
    EXPECT_EQ(j["observed"]["classification"], "growing");
    EXPECT_EQ(j["observed"]["signals"]["current"]["classification"], "growing");
    EXPECT_TRUE(j["settling_time_2pct"].is_null());
    const Summary back = summary_from_json(j);
    EXPECT_EQ(back.observed.classification, "growing");
    EXPECT_EQ(back.observed_signals.size(), 3u);
    const std::string text = human_summary(s, back);
    EXPECT_EQ(text.find("did not diverge"), std::string::npos) << text;
    EXPECT_NE(text.find("observed: growing (in "), std::string::npos) << text;
  }
}

// A run that diverges before a fit is possible (α = 20 on Fig. 5: within 20 samples) is
// `diverged` (no fit: it was `unknown`), and that agrees with a growing prediction.
TEST(EnvelopeGrowth, ARunThatDivergesEarlyIsDivergedNotUnknown) {
  const Scenario s = fig5(20.0, 0.0, 1.0);
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.diverged);
  const Summary sum = summarize(s, trajectory_rows(r), r.diverged, r.t_diverge);
  EXPECT_LE(sum.samples, 30);
  EXPECT_EQ(sum.observed_signals[0].growth.classification, "unknown");
  EXPECT_EQ(sum.observed.classification, "diverged");
  EXPECT_EQ(sum.predicted_class, "growing");
  EXPECT_TRUE(classes_agree(sum.observed.classification, sum.predicted_class));
  EXPECT_FALSE(classes_agree("diverged", "decaying"));
  EXPECT_FALSE(classes_agree("sustained", "growing"));
  EXPECT_FALSE(sum.overshoot_pct);
  EXPECT_EQ(sum.step_metrics_withheld, "not reported: the run diverged");
}
