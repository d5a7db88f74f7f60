// mean_delay_samples: jitter enters the prediction with its mean (checked against the LinkModel
// draws that simulate uses).
#include <gtest/gtest.h>

#include <cmath>

#include "core/analysis/loop_model.hpp"
#include "core/scenario/config.hpp"
#include "core/loop/link_model.hpp"

using namespace doblab;
using namespace doblab::analysis;

TEST(AnalysisJitterMean, MeansOfTheJitterDistributions) {
  DelayParams d;
  d.samples = 1;
  d.fraction = 0.25;
  EXPECT_DOUBLE_EQ(mean_delay_samples(d), 1.25);
  d.jitter = JitterParams{JitterDistribution::uniform, 0.5};
  EXPECT_DOUBLE_EQ(mean_delay_samples(d), 1.5);
  d.jitter = JitterParams{JitterDistribution::exponential, 0.3};
  EXPECT_DOUBLE_EQ(mean_delay_samples(d), 1.55);
  d.jitter = JitterParams{JitterDistribution::normal, 0.1};  // far from 0: symmetric, mean = nominal
  EXPECT_NEAR(mean_delay_samples(d), 1.25, 1e-9);
  d.samples = 0;
  d.fraction = 0.0;
  d.jitter = JitterParams{JitterDistribution::normal, 1.0};  // clipped at 0: E[max(0, N)] (±3 clamp)
  EXPECT_NEAR(mean_delay_samples(d), 1.0 / std::sqrt(2.0 * M_PI), 2e-3);
}

TEST(AnalysisJitterMean, EqualsTheLinkModelAverage) {
  for (auto dist : {JitterDistribution::uniform, JitterDistribution::normal, JitterDistribution::exponential}) {
    DelayParams d;
    d.samples = 0;
    d.fraction = 0.2;
    d.jitter = JitterParams{dist, 0.6};
    LinkModel link(d, 0.0, LossParams{}, 7);
    double sum = 0.0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) sum += link.next().delay_samples;
    EXPECT_NEAR(sum / n, mean_delay_samples(d), 5e-3) << static_cast<int>(dist);
  }
}

TEST(AnalysisJitterMean, LoopDelayOfAScenarioIncludesTheMeans) {
  const Scenario s = load_scenario(std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml",
                                   {"network.command_delay.samples=1", "network.command_delay.jitter.scale=0.5",
                                    "network.state_delay.fraction=0.25"});
  EXPECT_DOUBLE_EQ(LoopParams::from(s).delay_samples, 1.0 + 0.25 + 0.25);
}
