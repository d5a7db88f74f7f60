// RobotMonitor (core/runtime/robot_monitor.hpp): each joint recorded by its own monitor engine,
// the rows written by k then axis as simulate writes them (a joint's gap skips only its row), a
// record naming an axis outside the robot rejected, and the run's verdicts over the joints.
#include <gtest/gtest.h>

#include <sstream>

#include "core/runtime/robot_monitor.hpp"
#include "core/scenario/config.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;
using nlohmann::json;

namespace {

TelemetryRecord plant(std::int64_t k, double q) {
  TelemetryRecord p;
  p.plant.k = k;
  p.plant.t = 1e-3 * static_cast<double>(k);
  p.plant.q = q;
  return p;
}

ControllerRecord controller(std::int64_t k) {
  ControllerRecord c;
  c.k = k;
  c.out = ControllerOutput{0.5, 0.0, 0.0, 1.0};
  return c;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::istringstream in(test::read_text(path));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(RobotMonitor, RowsByKThenAxisAJointsGapSkipsOnlyItsRowAndForeignAxesAreRejected) {
  const Scenario s = load_scenario(test::fixture("arm_short.yaml"), {"duration=0.005", "faults=[]"});
  ASSERT_EQ(s.samples(), 5);
  test::TempDir dir;
  RunRecord record(dir.str(), 17, /*with_axis=*/true);
  record.create();
  RobotMonitor m(s, "42", "d", record);
  for (std::uint32_t axis = 0; axis < 2; ++axis) {
    std::vector<TelemetryRecord> t;
    std::vector<ControllerRecord> c;
    for (std::int64_t k = 0; k < 5; ++k) {
      if (axis == 1 && k == 2) continue;  // joint 1's sample 2 never came
      t.push_back(plant(k, 10.0 * axis + static_cast<double>(k)));
      c.push_back(controller(k));
    }
    m.telemetry(axis, t, true);
    m.controller_status(axis, c, true);
    const json end{{"telemetry_published", 5}, {"axis", axis}};
    EXPECT_TRUE(m.event(EventRecord{5, 1, "plant", "end", end.dump(), axis}, "plant"));
    EXPECT_FALSE(m.controller_ended());
    EXPECT_TRUE(m.event(EventRecord{4, 1, "controller", "end", end.dump(), axis}, "controller"));
    m.poll();
    // Joint 0 alone: its rows wait until joint 1 has settled their k (rows by k, then axis).
    if (axis == 0) {
      EXPECT_EQ(m.rows_written(), 0);
    }
  }
  m.telemetry(7, {plant(0, 99.0)}, true);  // no joint 7
  m.poll(true);
  record.flush();
  EXPECT_TRUE(m.plant_ended());
  EXPECT_TRUE(m.controller_ended());
  const std::vector<std::string> lines = lines_of(dir.str() + "/trajectory.csv");
  ASSERT_EQ(lines.size(), 1u + 9u);
  EXPECT_EQ(lines[0].rfind("k,t,axis,q_ref,q,", 0), 0u) << lines[0];
  const std::vector<std::string> k_axis{"0/0", "0/1", "1/0", "1/1", "2/0", "3/0", "3/1", "4/0", "4/1"};
  for (std::size_t i = 0; i < k_axis.size(); ++i) {
    const std::string& l = lines[1 + i];
    const std::size_t c1 = l.find(','), c2 = l.find(',', c1 + 1), c3 = l.find(',', c2 + 1);
    EXPECT_EQ(l.substr(0, c1) + "/" + l.substr(c2 + 1, c3 - c2 - 1), k_axis[i]) << l;
  }
  EXPECT_EQ(m.rows_written(), 9);
  const json j = m.summary();
  EXPECT_FALSE(j["complete"].get<bool>());
  ASSERT_EQ(j["missing"].size(), 1u);
  EXPECT_EQ(j["missing"][0]["axis"], 1);
  EXPECT_EQ(j["axes"][0]["record"]["rejected_by_reason"]["axis"], 1);
  EXPECT_TRUE(j["axes"][0]["complete"].get<bool>());
  EXPECT_EQ(j["axes"][1]["record"]["rows"], 4);
  EXPECT_EQ(j["robot"], "planar_2r");
}
