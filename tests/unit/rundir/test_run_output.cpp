#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/scenario/config.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/simulator.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(RunOutput, CsvRoundTripIsBitExact) {
  std::vector<TrajectoryRow> rows;
  const double awkward[] = {1.0 / 3.0, -2.0 / 7.0, 1e-300, 4.9406564584124654e-324, 1.7976931348623157e308,
                            0.1 + 0.2, -0.0, 123456789.123456789, std::nextafter(1.0, 2.0), 6.02214076e23};
  for (int k = 0; k < 10; ++k) {
    TrajectoryRow r;
    r.k = k * 1000003LL;
    double* f[] = {&r.t, &r.q_ref, &r.q, &r.qdot, &r.current, &r.tau_dis, &r.tau_dis_hat, &r.current_applied,
                   &r.qdd_des, &r.q_meas, &r.v_meas};
    for (int i = 0; i < 11; ++i) *f[i] = awkward[(k + i) % 10] * (i % 2 ? -1.0 : 1.0);
    rows.push_back(r);
  }
  test::TempDir dir;
  const std::string path = dir.str() + "/trajectory.csv";
  write_trajectory_csv(path, rows);
  EXPECT_EQ(test::read_text(path).rfind("k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,", 0), 0u);
  const auto back = read_trajectory_csv(path);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(back[k].k, rows[k].k);
    const double* a[] = {&rows[k].t, &rows[k].q_ref, &rows[k].q, &rows[k].qdot, &rows[k].current,
                         &rows[k].tau_dis, &rows[k].tau_dis_hat, &rows[k].current_applied, &rows[k].qdd_des,
                         &rows[k].q_meas, &rows[k].v_meas};
    const double* b[] = {&back[k].t, &back[k].q_ref, &back[k].q, &back[k].qdot, &back[k].current,
                         &back[k].tau_dis, &back[k].tau_dis_hat, &back[k].current_applied, &back[k].qdd_des,
                         &back[k].q_meas, &back[k].v_meas};
    for (int i = 0; i < 11; ++i) EXPECT_EQ(std::memcmp(a[i], b[i], sizeof(double)), 0) << k << "," << i;
  }
}

TEST(RunOutput, SimulationRowsAndSummaryJson) {
  const Scenario s = test::paper_scenario("fig5.yaml");
  const SimulationResult r = simulate(s);
  const auto rows = trajectory_rows(r);
  ASSERT_EQ(rows.size(), 1000u);
  EXPECT_EQ(rows[10].q, r.samples[10].plant.q);
  EXPECT_EQ(rows[10].current, r.samples[10].controller.current);
  EXPECT_EQ(rows[10].tau_dis_hat, r.samples[10].controller.tau_hat);
  EXPECT_EQ(rows[10].t, 10 * s.sample_time);
  const Summary sum = summarize(s, rows, r.diverged, r.t_diverge);
  const auto j = summary_json(sum);
  EXPECT_EQ(j.at("samples").get<std::int64_t>(), 1000);
  EXPECT_FALSE(j.at("diverged").get<bool>());
  EXPECT_TRUE(j.at("t_diverge").is_null());
  EXPECT_EQ(j.at("rms_error").get<double>(), sum.rms_error);
  const auto sj = scenario_json(s);
  EXPECT_DOUBLE_EQ(sj.at("x").get<double>(), 0.75);
  EXPECT_EQ(sj.at("dob_variant").get<std::string>(), "paper");
  EXPECT_NE(human_summary(s, sum).find("stable"), std::string::npos);
}

TEST(RunOutput, PrecisionSetsSignificantDigitsAndTheSidecarNamesUnits) {
  TrajectoryRow r;
  r.k = 7;
  r.t = 1.0 / 3.0;
  r.q = -2.0 / 7.0;
  std::string line;
  append_trajectory_line(line, r, 6);
  EXPECT_EQ(line, "7,0.333333,0,-0.285714,0,0,0,0,0,0,0,0\n");
  line.clear();
  append_trajectory_line(line, r);  // default 17: round trip
  EXPECT_EQ(line.rfind("7,0.33333333333333331,0,-0.2857142857142857,", 0), 0u) << line;
  const auto j = trajectory_columns_json(6);
  EXPECT_EQ(j["precision"], 6);
  ASSERT_EQ(j["columns"].size(), 12u);  // one per CSV column, in order
  std::string names;
  for (const auto& c : j["columns"]) {
    if (!names.empty()) names += ',';
    names += c["name"].get<std::string>();
  }
  EXPECT_EQ(names, trajectory_csv_header());
  EXPECT_EQ(j["columns"][4]["unit"], "rad/s");        // qdot
  EXPECT_EQ(j["columns"][9]["unit"], "rad/s^2");      // qdd_des
  EXPECT_EQ(timing_columns_json()["columns"].size(), 10u);
  // simulate's writer takes output.precision from the scenario
  Scenario s = test::paper_scenario("fig5.yaml");
  s.output_precision = 5;
  test::TempDir dir;
  write_run_trajectory(dir.str(), {r}, s);
  EXPECT_EQ(test::read_text(dir.str() + "/trajectory.csv"),
            std::string(trajectory_csv_header()) + "\n7,0.33333,0,-0.28571,0,0,0,0,0,0,0,0\n");
  EXPECT_EQ(nlohmann::json::parse(test::read_text(dir.str() + "/trajectory.columns.json"))["precision"], 5);
}

TEST(RunOutput, OutputPrecisionIsValidated) {
  const std::string cfg = std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml";
  EXPECT_EQ(load_scenario(cfg).output_precision, 17);
  EXPECT_EQ(load_scenario(cfg, {"output.precision=6"}).output_precision, 6);
  for (const char* bad : {"20", "2", "abc"}) {
    try {
      load_scenario(cfg, {std::string("output.precision=") + bad});
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("--set output.precision: output.precision: expected an integer in "
                                                   "[3, 17], got '") + bad + "'");
    }
  }
}
