#include <gtest/gtest.h>

#include <cmath>

#include "core/loop/link_model.hpp"

using namespace doblab;

namespace {
LossParams loss(LossModel m, double burst = 4.0, std::uint64_t seed = 7) {
  LossParams l;
  l.model = m;
  l.burst_length = burst;
  l.seed = seed;
  return l;
}
}  // namespace

TEST(LinkModel, SeededRunsRepeatAndStreamsDiffer) {
  DelayParams d;
  d.samples = 1;
  d.jitter = JitterParams{JitterDistribution::normal, 0.3};
  LinkModel a(d, 0.2, loss(LossModel::bernoulli), 1), b(d, 0.2, loss(LossModel::bernoulli), 1);
  LinkModel c(d, 0.2, loss(LossModel::bernoulli), 2), e(d, 0.2, loss(LossModel::bernoulli, 4.0, 8), 1);
  int differ_c = 0, differ_e = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto x = a.next(), y = b.next(), z = c.next(), w = e.next();
    ASSERT_EQ(x.lost, y.lost);
    ASSERT_EQ(x.delay_samples, y.delay_samples);
    differ_c += x.delay_samples != z.delay_samples;
    differ_e += x.delay_samples != w.delay_samples;
  }
  EXPECT_GT(differ_c, 900);
  EXPECT_GT(differ_e, 900);
  EXPECT_TRUE(a.impaired());
  EXPECT_FALSE(LinkModel(DelayParams{}, 0.0, loss(LossModel::bernoulli), 1).impaired());
}

TEST(LinkModel, BernoulliRate) {
  for (double p : {0.01, 0.1, 0.5}) {
    LinkModel m(DelayParams{}, p, loss(LossModel::bernoulli), 3);
    const int n = 200000;
    int lost = 0;
    for (int k = 0; k < n; ++k) lost += m.next().lost;
    const double sigma = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(static_cast<double>(lost) / n, p, 5 * sigma) << p;
  }
  LinkModel none(DelayParams{}, 0.0, loss(LossModel::bernoulli), 3);
  for (int k = 0; k < 1000; ++k) ASSERT_FALSE(none.next().lost);
}

TEST(LinkModel, GilbertElliottMeanLossAndBurstLength) {
  for (auto [p, burst] : {std::pair{0.2, 4.0}, std::pair{0.05, 10.0}, std::pair{0.3, 1.5}}) {
    LinkModel m(DelayParams{}, p, loss(LossModel::gilbert_elliott, burst), 5);
    const int n = 400000;
    int lost = 0, bursts = 0;
    bool prev = false;
    for (int k = 0; k < n; ++k) {
      const bool l = m.next().lost;
      lost += l;
      if (l && !prev) ++bursts;
      prev = l;
    }
    EXPECT_NEAR(static_cast<double>(lost) / n, p, 0.1 * p) << p;
    EXPECT_NEAR(static_cast<double>(lost) / bursts, burst, 0.05 * burst) << burst;
  }
}

TEST(LinkModel, JitterBoundsAndMeans) {
  const int n = 100000;
  auto run = [&](JitterDistribution dist, double scale, double& lo, double& hi, double& mean) {
    DelayParams d;
    d.samples = 2;
    d.fraction = 0.25;
    d.jitter = JitterParams{dist, scale};
    LinkModel m(d, 0.0, loss(LossModel::bernoulli), 9);
    lo = 1e9, hi = -1e9, mean = 0;
    for (int k = 0; k < n; ++k) {
      const double x = m.next().delay_samples;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
      mean += x / n;
    }
  };
  double lo, hi, mean;
  run(JitterDistribution::uniform, 0.5, lo, hi, mean);
  EXPECT_GE(lo, 2.25);
  EXPECT_LT(hi, 2.75);
  EXPECT_LT(lo, 2.26);
  EXPECT_GT(hi, 2.74);
  EXPECT_NEAR(mean, 2.5, 0.005);
  run(JitterDistribution::normal, 0.2, lo, hi, mean);
  EXPECT_GE(lo, 2.25 - 0.6 - 1e-12);
  EXPECT_LE(hi, 2.25 + 0.6 + 1e-12);
  EXPECT_NEAR(mean, 2.25, 0.005);
  run(JitterDistribution::exponential, 0.4, lo, hi, mean);
  EXPECT_GE(lo, 2.25);
  EXPECT_NEAR(mean, 2.65, 0.01);
  // Never negative, even with a large normal jitter around a zero delay.
  DelayParams z;
  z.jitter = JitterParams{JitterDistribution::normal, 1.0};
  LinkModel m(z, 0.0, loss(LossModel::bernoulli), 1);
  for (int k = 0; k < 10000; ++k) ASSERT_GE(m.next().delay_samples, 0.0);
  // No jitter: exactly samples + fraction.
  DelayParams c;
  c.samples = 3;
  c.fraction = 0.5;
  LinkModel cm(c, 0.0, loss(LossModel::bernoulli), 1);
  EXPECT_EQ(cm.next().delay_samples, 3.5);
}
