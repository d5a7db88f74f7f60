// delayed_loop: the structural delay (z^−d analytic, argument-principle stability, Aberth poles)
// agrees with the dense augmented composition of loop_model for every block variant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/analysis/analyzer.hpp"
#include "core/analysis/delayed_loop.hpp"
#include "core/analysis/frequency_response.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

LoopParams fig5(double delay) {
  LoopParams p;
  p.sample_time = 1e-3;
  p.alpha = 1.0;
  p.dob_bandwidth = 750;
  p.kp = 1000;
  p.kd = 250;
  p.delay_samples = delay;
  return p;
}

std::vector<LoopParams> variants(double delay) {
  std::vector<LoopParams> v;
  v.push_back(fig5(delay));
  LoopParams p = fig5(delay);
  p.alpha = 0.3;
  p.dob_variant = DobVariant::time_aligned;
  v.push_back(p);
  p = fig5(delay);
  p.derivative_on = DerivativeOn::measurement;
  p.velocity_bandwidth = 2000.0;
  p.velocity_filter = VelocityFilter::digital;
  v.push_back(p);
  p = fig5(delay);
  p.alpha = 0.5;
  p.velocity_bandwidth = 2000.0;
  p.velocity_filter = VelocityFilter::analog;
  v.push_back(p);
  return v;
}

// Largest distance from a pole of `a` to the nearest pole of `b`, both ways.
double pole_set_distance(const std::vector<Pole>& a, const std::vector<Pole>& b) {
  double worst = 0.0;
  for (const auto* pair : {&a, &b}) {
    const auto& from = *pair;
    const auto& to = pair == &a ? b : a;
    for (const auto& x : from) {
      double best = 1e9;
      for (const auto& y : to) best = std::min(best, std::abs(x - y));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

const std::vector<double> kDelays = {0.0, 0.5, 1.0, 1.3, 2.0, 3.7, 5.0};

}  // namespace

TEST(AnalysisDelayedLoop, PolesEqualTheDenseEigenvalues) {
  for (double d : {0.0, 0.5, 1.0, 1.3, 2.0, 3.7, 5.0, 10.0, 20.5}) {
    for (const LoopParams& p : variants(d)) {
      const PlantModel plant = plant_model(p, true);
      const auto dense = significant_poles(compose_loop(p, LoopBreak::none, plant).A);
      const auto structural = delayed_poles(compose_delayed(p, LoopBreak::none, plant));
      EXPECT_LT(pole_set_distance(dense, structural), 1e-9) << "delay " << d << " alpha " << p.alpha;
      EXPECT_NEAR(max_modulus(dense), max_modulus(structural), 1e-11) << "delay " << d;
    }
  }
}

TEST(AnalysisDelayedLoop, InnerPolesWithoutTheDriftModeEqualTheDenseDeflation) {
  for (double d : {0.0, 1.0, 2.5, 5.0}) {
    for (const LoopParams& p : variants(d)) {
      const PlantModel plant = plant_model(p, false);
      const auto dense = inner_poles(p, plant);  // short delays: dense deflation
      const auto c = characteristic_polynomial(compose_delayed(p, LoopBreak::inner_closed, plant));
      // P(1) = 0: the drift mode is a root of the structural polynomial.
      double sum = 0.0, scale = 0.0;
      for (double v : c) {
        sum += v;
        scale = std::max(scale, std::abs(v));
      }
      EXPECT_LT(std::abs(sum), 1e-12 * scale) << d;
      EXPECT_EQ(c.size(), static_cast<std::size_t>(compose_delayed(p, LoopBreak::inner_closed, plant).degree() + 1));
    }
  }
  // Long delay (structural path) against the dense deflation computed directly.
  LoopParams p = fig5(12.0);
  p.alpha = 0.2;
  const PlantModel plant = plant_model(p, false);
  ASSERT_TRUE(structured(plant));
  const auto structural = inner_poles(p, plant);
  LoopParams q = p;
  const DiscreteSystem sys = compose_loop(q, LoopBreak::inner_closed, plant);
  auto all = significant_poles(sys.A);
  // Remove the one drift pole at z = 1 from the dense set.
  auto it = std::min_element(all.begin(), all.end(),
                             [](const Pole& a, const Pole& b) { return std::abs(a - 1.0) < std::abs(b - 1.0); });
  EXPECT_LT(std::abs(*it - 1.0), 1e-7);
  all.erase(it);
  EXPECT_LT(pole_set_distance(all, structural), 1e-7);
}

TEST(AnalysisDelayedLoop, FrequencyResponsesEqualTheDenseOnes) {
  for (double d : kDelays) {
    for (const LoopParams& p : variants(d)) {
      for (LoopBreak brk : {LoopBreak::position, LoopBreak::plant_input, LoopBreak::inner_open}) {
        const PlantModel plant = plant_model(p, brk != LoopBreak::inner_open);
        const DiscreteSystem dense = compose_loop(p, brk, plant);
        const DelayedLoop structural = compose_delayed(p, brk, plant);
        for (double theta : {1e-4, 0.01, 0.3, 1.0, 2.0, 3.0, 3.14159}) {
          const auto a = frequency_response(dense, theta);
          const auto b = frequency_response(structural, theta);
          EXPECT_LT(std::abs(a - b), 1e-9 * std::max(1.0, std::abs(a))) << "delay " << d << " theta " << theta;
        }
      }
    }
  }
}

TEST(AnalysisDelayedLoop, ArgumentPrincipleCountsTheDenseEigenvalues) {
  for (double d : {0.0, 1.0, 1.5, 4.0, 10.0, 15.25}) {
    for (double alpha : {0.002, 0.006, 0.05, 0.5, 0.8, 1.5, 2.0, 3.0}) {
      LoopParams p = fig5(d);
      p.alpha = alpha;
      const PlantModel plant = plant_model(p, true);
      const DelayedLoop s = compose_delayed(p, LoopBreak::none, plant);
      Eigen::EigenSolver<Eigen::MatrixXd> es(balance(compose_loop(p, LoopBreak::none, plant).A), false);
      int inside = 0, inside_r = 0;
      const double r = 1.0 - kStabilityTolerance;
      for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
        inside += std::abs(es.eigenvalues()(i)) < 1.0 ? 1 : 0;
        inside_r += std::abs(es.eigenvalues()(i)) < r ? 1 : 0;
      }
      EXPECT_EQ(zeros_inside(s, 1.0), inside) << "delay " << d << " alpha " << alpha;
      // (on |z| = 1 exactly the open loop's z = 1 poles lie on the contour: the factored form
      // is used on r = 1 − 1e-11 only)
      EXPECT_EQ(zeros_inside_factored(s, r), inside_r) << "delay " << d << " alpha " << alpha;
      EXPECT_EQ(is_stable(s), is_stable(significant_poles(compose_loop(p, LoopBreak::none, plant).A)));
    }
  }
}

TEST(AnalysisDelayedLoop, StableIntervalsEqualTheDensePredicate) {
  // The structural predicate bisects to the same boundaries as the dense one (1e-9 relative).
  for (double d : {0.0, 0.5, 1.0, 2.0, 3.3, 5.0}) {
    const LoopParams p = fig5(d);
    const PlantModel plant = plant_model(p, true);
    IntervalScan scan = alpha_scan(p);
    auto dense = stable_intervals(
        [&](double a) {
          LoopParams q = p;
          q.alpha = a;
          return is_stable(significant_poles(compose_loop(q, LoopBreak::none, plant).A));
        },
        scan);
    auto structural = stable_intervals(
        [&](double a) {
          LoopParams q = p;
          q.alpha = a;
          return is_stable(compose_delayed(q, LoopBreak::none, plant));
        },
        scan);
    ASSERT_EQ(dense.size(), structural.size()) << d;
    for (std::size_t i = 0; i < dense.size(); ++i) {
      EXPECT_NEAR(structural[i].lo, dense[i].lo, 1e-9 * dense[i].lo) << d;
      ASSERT_EQ(dense[i].hi.has_value(), structural[i].hi.has_value());
      if (dense[i].hi) {
        EXPECT_NEAR(*structural[i].hi, *dense[i].hi, 1e-9 * *dense[i].hi) << d;
      }
    }
  }
}

TEST(AnalysisDelayedLoop, LongDelayAnalysisIsStructuralAndConsistent) {
  // d = 100: the analysis runs on the structural path; its α interval ends are boundaries of
  // the structural predicate and the reported max |pole| agrees with the verdict.
  LoopParams p = fig5(100.0);
  p.alpha = 0.5;
  p.kp = 4;
  p.kd = 4;
  p.dob_bandwidth = 20;
  const PlantModel plant = plant_model(p, true);
  ASSERT_TRUE(structured(plant));
  const auto intervals = discrete_alpha_intervals(p);
  ASSERT_FALSE(intervals.empty());
  for (const auto& i : intervals) {
    ASSERT_TRUE(i.hi.has_value());
    for (double end : {i.lo, *i.hi}) {
      if (end == 0.0) continue;
      LoopParams in = p, out = p;
      in.alpha = end * (end == i.lo ? 1 + 1e-7 : 1 - 1e-7);
      out.alpha = end * (end == i.lo ? 1 - 1e-7 : 1 + 1e-7);
      EXPECT_TRUE(outer_stable(in, plant));
      EXPECT_FALSE(outer_stable(out, plant));
      // the dense eigenvalues (still affordable at d = 100) agree
      const auto dense_in = significant_poles(compose_loop(in, LoopBreak::none, plant).A);
      const auto dense_out = significant_poles(compose_loop(out, LoopBreak::none, plant).A);
      EXPECT_TRUE(is_stable(dense_in));
      EXPECT_FALSE(is_stable(dense_out));
      // Aberth roots of the structural polynomial: max |p| to 1e-9
      EXPECT_NEAR(max_modulus(outer_poles(in, plant)), max_modulus(dense_in), 1e-9);
      EXPECT_NEAR(max_modulus(outer_poles(out, plant)), max_modulus(dense_out), 1e-9);
    }
  }
}

TEST(AnalysisDelayedLoop, FactoredCountEqualsThePlainCountForLongDelays) {
  for (double d : {50.0, 100.5, 300.0}) {
    for (double alpha : {0.01, 0.05, 0.2, 0.5, 1.0, 4.0}) {
      LoopParams p = fig5(d);
      p.alpha = alpha;
      p.kp = 4;
      p.kd = 4;
      p.dob_bandwidth = 20;
      const DelayedLoop s = compose_delayed(p, LoopBreak::none, plant_model(p, true));
      const int plain = zeros_inside(s, 1.0 - kStabilityTolerance);
      EXPECT_GT(plain, 0);
      EXPECT_EQ(zeros_inside_factored(s, 1.0 - kStabilityTolerance), plain) << d << " " << alpha;
      // and the count agrees with the Aberth roots
      int inside = 0;
      for (const auto& z : delayed_poles(s)) inside += std::abs(z) < 1.0 - kStabilityTolerance ? 0 : 1;
      EXPECT_EQ(inside == 0, plain == s.degree()) << d << " " << alpha;
    }
  }
}
