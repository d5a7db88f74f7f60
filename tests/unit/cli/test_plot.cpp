// `doblab plot`: the figure is checked by its data (plot_run.py's manifest), not by pixels.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

nlohmann::json axis(const nlohmann::json& manifest, const std::string& name) {
  for (const auto& a : manifest["axes"]) {
    if (a["name"] == name) return a;
  }
  return nullptr;
}

}  // namespace

TEST(DashboardPlot, OverlaysRunsWithUnitsMarkersAndThePrediction) {
  test::TempDir d;
  const std::string a = d.str() + "/a", b = d.str() + "/b";
  ASSERT_EQ(test::run_command(test::doblab_bin() + " simulate " + test::paper("fig6_regulation.yaml") + " --out " + a).exit_code, 0);
  ASSERT_EQ(test::run_command(test::doblab_bin() + " simulate " + test::paper("fig6_regulation_alpha005.yaml") +
                              " --set duration=0.5 --out " + b).exit_code, 0);
  {
    std::ofstream ev(a + "/events.jsonl");
    ev << "{\"k\":3000,\"source\":\"launcher\",\"kind\":\"fault_injected\",\"detail\":{}}\n"
          "{\"k\":0,\"source\":\"plant\",\"kind\":\"mode\",\"detail\":{}}\n"
          "{\"k\":1000,\"source\":\"plant\",\"kind\":\"fault_start\",\"detail\":{\"fault\":0,\"kind\":\"sensor_bias\"}}\n"
          "{\"k\":2000,\"source\":\"plant\",\"kind\":\"fault_end\",\"detail\":{\"fault\":0,\"kind\":\"sensor_bias\"}}\n";
    for (int k = 5000; k < 5025; ++k) ev << "{\"k\":" << k << ",\"source\":\"plant\",\"kind\":\"watchdog_trip\",\"detail\":{}}\n";
  }
  const std::string png = d.str() + "/fig.png", man = d.str() + "/fig.json";
  const auto r = test::run_command(test::doblab_bin() + " plot " + a + " " + b + " --config " +
                                   test::paper("fig6_regulation.yaml") + " --out " + png + " --manifest " + man);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::read_text(png).substr(1, 3), "PNG");
  const auto m = nlohmann::json::parse(test::read_text(man));
  ASSERT_EQ(m["axes"].size(), 9u);
  const auto pos = axis(m, "position");
  EXPECT_NE(pos["ylabel"].get<std::string>().find("[rad]"), std::string::npos);
  EXPECT_EQ(pos["xlabel"], "t [s]");
  ASSERT_EQ(pos["series"].size(), 6u);  // per run: q_ref, q, the linear model's q
  EXPECT_EQ(pos["series"][1]["points"], 10000);  // run a: 1 s at 10 kHz, every sample
  EXPECT_EQ(pos["series"][4]["points"], 5000);   // run b: 0.5 s
  EXPECT_NE(pos["series"][2]["label"].get<std::string>().find("linear model"), std::string::npos);
  EXPECT_NE(axis(m, "current")["ylabel"].get<std::string>().find("[A]"), std::string::npos);
  EXPECT_NE(axis(m, "disturbance")["ylabel"].get<std::string>().find("[N·m]"), std::string::npos);
  EXPECT_EQ(axis(m, "current")["series"].size(), 4u);
  // Markers on every time axis: the injected fault and the fault window's two edges; "mode" is
  // none, and 25 watchdog trips (over 20) stay in their lane.
  for (const char* name : {"position", "error", "current", "disturbance", "counters", "watchdog"}) {
    EXPECT_EQ(axis(m, name)["markers"], 3) << name;
  }
  const auto lanes = axis(m, "lanes");
  EXPECT_EQ(lanes["lanes"], nlohmann::json::parse(R"([{"lane":"fault window","count":1},{"lane":"fault_injected","count":1},)"
                                                  R"({"lane":"watchdog_trip","count":25}])"))  // in order of first appearance
      << lanes.dump();
  EXPECT_EQ(lanes["spans"], 1);
  EXPECT_EQ(axis(m, "latency")["series"].size(), 0u);  // simulate runs have no latency

  const std::string pdf = d.str() + "/fig.pdf";
  ASSERT_EQ(test::run_command(test::doblab_bin() + " plot " + a + " --out " + pdf).exit_code, 0);
  EXPECT_EQ(test::read_text(pdf).substr(0, 4), "%PDF");
  // one run as SVG: q_ref, q and the prediction each in its own colour
  const std::string svg = d.str() + "/fig.svg", one = d.str() + "/one.json";
  ASSERT_EQ(test::run_command(test::doblab_bin() + " plot " + a + " --out " + svg + " --manifest " + one).exit_code, 0);
  EXPECT_NE(test::read_text(svg).find("<svg"), std::string::npos);
  const auto single = axis(nlohmann::json::parse(test::read_text(one)), "position")["series"];
  ASSERT_EQ(single.size(), 3u);
  EXPECT_NE(single[0]["color"], single[1]["color"]);
  EXPECT_NE(single[1]["color"], single[2]["color"]);
  EXPECT_NE(single[0]["color"], single[2]["color"]);
}

TEST(DashboardPlot, BadInputIsExitTwoWithTheReason) {
  test::TempDir d;
  auto r = test::run_command(test::doblab_bin() + " plot " + d.str() + " --out " + d.str() + "/x.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no trajectory.csv"), std::string::npos) << r.output;
  r = test::run_command(test::doblab_bin() + " plot " + d.str() + " --out " + d.str() + "/x.jpg");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("expected a .png, .svg or .pdf"), std::string::npos) << r.output;
  r = test::run_command(test::doblab_bin() + " plot " + d.str());
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_command(test::doblab_bin() + " dashboard " + d.str() + "/nope --http 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a directory"), std::string::npos) << r.output;
  r = test::run_command(test::doblab_bin() + " run " + test::paper("fig6_regulation.yaml") + " --dashboard --no-monitor");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--dashboard needs the monitor"), std::string::npos) << r.output;
  r = test::run_command(test::doblab_bin() + " run " + test::paper("fig6_regulation.yaml") + " --dashboard 70000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("PORT must be in [0, 65535]"), std::string::npos) << r.output;
  r = test::run_command(test::doblab_bin() + " dashboard " + d.str() + " --http 99999");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("port"), std::string::npos) << r.output;
}
