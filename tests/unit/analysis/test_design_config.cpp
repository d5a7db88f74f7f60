// doblab design CONFIG: the design read from a scenario holds, checked with analyze() on every
// inertia of the range — stable, Eq. 13/14 (numerical peaks), and the stated worst margins.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "core/analysis/analyzer.hpp"
#include "core/study/sweep.hpp"
#include "core/scenario/config.hpp"

using namespace doblab;
using namespace doblab::analysis;

namespace {

std::string cli_output(const std::string& args, int& code) {
  const std::string cmd = std::string(DOBLAB_BIN_DIR) + "/doblab " + args + " 2>/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

const std::string kFig6 = std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml";

}  // namespace

TEST(AnalysisDesignConfig, EveryInertiaInTheRangeMeetsTheStatedMargins) {
  for (const std::string delay : {"0", "1"}) {
    int code = -1;
    const auto out = cli_output("design " + kFig6 + " --set network.command_delay.samples=" + delay +
                                    " --inertia-range 0.002 0.004 --json",
                                code);
    ASSERT_EQ(code, 0) << out;
    const auto j = nlohmann::json::parse(out);
    ASSERT_TRUE(j["feasible"].get<bool>());
    EXPECT_EQ(j["inner_constraint"].get<std::string>().rfind(delay == "0" ? "closed" : "numerical", 0), 0u);
    EXPECT_NE(j["yaml"].get<std::string>().find("nominal_inertia:"), std::string::npos);
    const double g = j["g_dob"], jmn = j["nominal_inertia"];
    const auto& m = j["margin"];
    for (int i = 0; i <= 8; ++i) {
      const double jm = 0.002 * std::pow(2.0, i / 8.0);
      const Scenario s = load_scenario(kFig6, {override_text("plant.inertia", jm), "controller.alpha=null",
                                               override_text("controller.nominal_inertia", jmn),
                                               override_text("controller.dob.bandwidth", g),
                                               "network.command_delay.samples=" + delay});
      const AnalysisResult r = analyze(s);
      EXPECT_TRUE(r.outer.stable) << jm;
      EXPECT_TRUE(r.inner.stable) << jm;
      EXPECT_TRUE(r.inner.eq13_holds) << "delay " << delay << " J_m " << jm << " S_i " << r.inner.s_peak.value;
      EXPECT_TRUE(r.inner.eq14_holds) << "delay " << delay << " J_m " << jm;
      EXPECT_LE(r.outer.s_peak.value, m["worst_S_o_peak"].get<double>() * (1 + 1e-6)) << jm;
      EXPECT_LE(r.outer.max_pole_modulus, m["worst_max_pole_modulus"].get<double>() * (1 + 1e-9)) << jm;
      ASSERT_TRUE(r.outer.position.gain_margin && r.outer.position.phase_margin_deg);
      EXPECT_GE(*r.outer.position.gain_margin, m["worst_gain_margin"].get<double>() * (1 - 1e-6)) << jm;
      EXPECT_GE(*r.outer.position.phase_margin_deg, m["worst_phase_margin_deg"].get<double>() - 1e-6) << jm;
      ASSERT_TRUE(r.outer.input.delay_margin_samples);
      EXPECT_GE(*r.outer.input.delay_margin_samples, m["worst_delay_margin_samples"].get<double>() * (1 - 1e-6)) << jm;
    }
  }
}
