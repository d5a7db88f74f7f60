// MissRateWatch (core/runtime/miss_rate_watch.hpp): a window over 1 % misses warns once with the
// sample time and g_DOb that keep x; under it, or in lockstep, nothing.
#include <gtest/gtest.h>

#include "core/runtime/miss_rate_watch.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(MissRateWatch, AWindowOverOnePercentWarnsOnceWithTheRescaledLoop) {
  // Fig. 6 at 10 kHz in realtime: windows of 1000 samples (0.1 s), x = 1·1000·1e-4 = 0.1
  const Scenario s = test::paper_scenario("fig6_regulation.yaml", {"mode=realtime"});
  runtime::MissRateWatch w(s);
  for (int k = 0; k < 10'000; ++k) w.add(k % 20 == 0);  // 5 %
  const auto warning = w.take_warning();
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("5.0 % of the last 1000 samples missed their deadline"), std::string::npos) << *warning;
  EXPECT_NE(warning->find("--set sample_time=0.0005 --set controller.dob.bandwidth=200 (x = alpha*g*T_s kept at 0.1)"),
            std::string::npos)
      << *warning;
  EXPECT_FALSE(w.take_warning());  // once for ten windows of it
  for (int k = 0; k < 10'000; ++k) w.add(k % 200 == 0);  // 0.5 %: quiet
  EXPECT_FALSE(w.take_warning());
  for (int k = 0; k < 10'000; ++k) w.add(k % 4 == 0);  // 25 %: beyond 5×, ten times longer
  const auto worse = w.take_warning();
  ASSERT_TRUE(worse);
  EXPECT_NE(worse->find("sample_time=0.001 --set controller.dob.bandwidth=100"), std::string::npos) << *worse;
  runtime::MissRateWatch lockstep(test::paper_scenario("fig6_regulation.yaml"));
  for (int k = 0; k < 20'000; ++k) lockstep.add(true);
  EXPECT_FALSE(lockstep.take_warning());
}
