// `expect:` (core/scenario/expectations.hpp): reading (strict, exact messages), the normalised form that
// loads back, and evaluation against synthetic run data: each check passes and fails.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/scenario/config.hpp"
#include "core/study/expectation_check.hpp"
#include "core/scenario/session.hpp"
#include "tests/unit/test_config_error.hpp"
#include "tests/unit/test_memory.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

// 1000 samples of 1 ms, Fig. 5 loop; `expect:` at line 6.
const std::string kBase =
    "name: t\n"
    "duration: 1.0\n"
    "sample_time: 1.0e-3\n"
    "plant: {inertia: 0.003, torque_constant: 0.25}\n"
    "controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 750.0}, pd: {kp: 1000.0, kd: 250.0}}\n";

Scenario with_expect(const std::string& expect, const std::string& faults = "") {
  return load_scenario_from_string(kBase + "expect: " + expect + "\n" + faults, "e.yaml");
}

std::string error_of(const std::string& expect) {
  return test::config_error_of([&] { with_expect(expect); }, expect);
}

// A run of 1000 rows: q_ref = 1, q = 1 − 0.1·0.99^k (error 0.1·0.99^k), current = k for k < 10
// and 0 after, q_meas = q + 0.01.
std::vector<TrajectoryRow> rows() {
  std::vector<TrajectoryRow> r(1000);
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i].k = static_cast<std::int64_t>(i);
    r[i].t = 1e-3 * static_cast<double>(i);
    r[i].q_ref = 1.0;
    r[i].q = 1.0 - 0.1 * std::pow(0.99, static_cast<double>(i));
    r[i].q_meas = r[i].q + 0.01;
    r[i].current = i < 10 ? static_cast<double>(i) : 0.0;
  }
  return r;
}

Observation observation(const Scenario& s, const std::string& cls = "decaying", bool diverged = false) {
  Observation o;
  o.summary = {{"rms_error", 0.02},  {"max_abs_q", 1.0},   {"max_abs_current", 9.0}, {"overshoot_pct", nullptr},
               {"diverged", diverged}, {"complete", true}, {"samples", 1000},
               {"observed", {{"classification", cls}, {"growth_rate_per_sample", -0.01005}}}};
  o.rows = rows();
  o.event_counts = std::map<std::string, std::int64_t>{{"fault_start", 2}, {"watchdog_trip", 1}};
  o.segments = analysis::predict_segments(s);
  return o;
}

std::vector<ExpectationResult> check(const std::string& expect, const std::string& cls = "decaying",
                                     bool diverged = false, const std::string& faults = "") {
  const Scenario s = with_expect(expect, faults);
  return evaluate(s, observation(s, cls, diverged));
}

}  // namespace

TEST(ExpectConfig, ReadsEveryKindOfExpectation) {
  const Scenario s = with_expect(
      "{stable: true, diverged: false, complete: true, classification: decaying, rms_error: {max: 0.05},"
      " overshoot_pct: {min: 1, max: 2}, growth_rate: {max: 0},"
      " max_abs_error_after: {t: 0.6, max: 0.01}, max_abs_current_between: {from: 0.3, to: 0.4, max: 5},"
      " windows: [{signal: tau_dis_hat, stat: mean, from: 0.1, to: 0.2, min: -1}],"
      " events: {watchdog_trip: 1, fault_start: {min: 1, max: 3}},"
      " predicted: {stable: true, unstable_from: null, segments: 1, max_x: {max: 1}, min_x: {min: 0.5},"
      " max_pole_modulus: {max: 0.999}}}");
  const Expectations& x = s.expect;
  EXPECT_TRUE(x.present);
  EXPECT_EQ(x.stable, true);
  EXPECT_EQ(x.diverged, false);
  EXPECT_EQ(x.complete, true);
  EXPECT_EQ(x.classification, "decaying");
  ASSERT_EQ(x.figures.size(), 3u);  // in kFigures order
  EXPECT_EQ(x.figures[0].key, "rms_error");
  EXPECT_EQ(x.figures[0].bounds.max, 0.05);
  EXPECT_FALSE(x.figures[0].bounds.min);
  EXPECT_EQ(x.figures[1].key, "overshoot_pct");
  EXPECT_EQ(x.figures[2].key, "growth_rate");
  ASSERT_EQ(x.windows.size(), 3u);
  EXPECT_EQ(x.windows[0].signal, "tau_dis_hat");
  EXPECT_EQ(x.windows[0].stat, "mean");
  EXPECT_EQ(x.windows[0].to, 0.2);
  EXPECT_EQ(x.windows[1].signal, "error");  // max_abs_error_after
  EXPECT_EQ(x.windows[1].stat, "max_abs");
  EXPECT_EQ(x.windows[1].from, 0.6);
  EXPECT_FALSE(x.windows[1].to);
  EXPECT_EQ(x.windows[1].bounds.max, 0.01);
  EXPECT_EQ(x.windows[2].signal, "current");  // max_abs_current_between
  EXPECT_EQ(x.windows[2].to, 0.4);
  ASSERT_EQ(x.events.size(), 2u);
  EXPECT_EQ(x.events[0].kind, "watchdog_trip");
  EXPECT_EQ(x.events[0].count.min, 1.0);
  EXPECT_EQ(x.events[0].count.max, 1.0);
  EXPECT_EQ(x.events[1].count.max, 3.0);
  EXPECT_EQ(x.predicted.stable, true);
  EXPECT_TRUE(x.predicted.has_unstable_from);
  EXPECT_FALSE(x.predicted.unstable_from);
  EXPECT_EQ(x.predicted.segments, 1);
  EXPECT_EQ(x.count(), 18u);
}

TEST(ExpectConfig, AbsentOrNullIsNoExpectations) {
  EXPECT_FALSE(load_scenario_from_string(kBase, "e.yaml").expect.present);
  EXPECT_FALSE(with_expect("null").expect.present);
}

TEST(ExpectConfig, ResolvedFormLoadsBackToTheSame) {
  const Scenario s = with_expect(
      "{stable: false, t_diverge: {min: 0.3}, max_abs_error_after: {t: 0.6, max: 0.01},"
      " events: {watchdog_trip: 1}, predicted: {unstable_from: 0.3, max_pole_modulus: {min: 1.1}}}");
  const nlohmann::json j = expectations_json(s.expect);
  EXPECT_EQ(j["windows"][0]["signal"], "error");
  EXPECT_TRUE(j["windows"][0]["to"].is_null());
  const Scenario back = with_expect(j.dump());  // JSON is YAML flow syntax
  EXPECT_EQ(expectations_json(back.expect), j);
  EXPECT_EQ(runtime::resolved_scenario(s)["expect"], j);
  EXPECT_TRUE(runtime::resolved_scenario(load_scenario_from_string(kBase, "e.yaml"))["expect"].is_null());
}

TEST(ExpectConfig, BadEntriesGiveExactMessages) {
  EXPECT_EQ(error_of("{rms_eror: {max: 1}}"),
            "e.yaml:6: expect.rms_eror: unknown key, did you mean 'rms_error'? (expected one of: classification, "
            "complete, diverged, events, growth_rate, max_abs_current, max_abs_current_between, max_abs_error_after, "
            "max_abs_q, overshoot_pct, predicted, rms_error, samples, settling_time_2pct, stable, t_diverge, "
            "windows)");
  EXPECT_EQ(error_of("{rms_error: 0.1}"), "e.yaml:6: expect.rms_error: expected a mapping, got '0.1'");
  EXPECT_EQ(error_of("{rms_error: {}}"),
            "e.yaml:6: expect.rms_error: expected {min: …, max: …} with at least one of them, got a mapping");
  EXPECT_EQ(error_of("{rms_error: {min: 2, max: 1}}"), "e.yaml:6: expect.rms_error.max: expected a number >= min (2), got '1'");
  EXPECT_EQ(error_of("{rms_error: {max: '1'}}"),
            "e.yaml:6: expect.rms_error.max: expected a number in [-1e+12, 1e+12] or null, got the quoted string '1' "
            "(a number must be written plain, without quotes or tags)");
  EXPECT_EQ(error_of("{}"), "e.yaml:6: expect: expected at least one expectation (stable, rms_error: {max: …}, "
                            "events, …), got a mapping");
  EXPECT_EQ(error_of("{stable: yes}"), "e.yaml:6: expect.stable: expected true or false, got 'yes'");
  EXPECT_EQ(error_of("{classification: stable}"),
            "e.yaml:6: expect.classification: expected one of decaying | sustained | growing | diverged, got 'stable'");
  EXPECT_EQ(error_of("{max_abs_error_after: {t: 0.6}}"),
            "e.yaml:6: expect.max_abs_error_after.max: required key is missing (expected a number in [0, 1e+12])");
  EXPECT_EQ(error_of("{max_abs_error_after: {t: 1.2, max: 1}}"),
            "e.yaml:6: expect.max_abs_error_after.t: expected a number in [0, 1], got '1.2'");
  EXPECT_EQ(error_of("{max_abs_error_after: {t: 1.0, max: 1}}"),
            "e.yaml:6: expect.max_abs_error_after.t: expected a time before the end of the run, got '1.0' (the run "
            "has 1000 samples (duration 1 s))");
  EXPECT_EQ(error_of("{max_abs_current_between: {from: 0.5, to: 0.5, max: 1}}"),
            "e.yaml:6: expect.max_abs_current_between.to: expected a time at least one sample_time after from (0.5 "
            "s), got '0.5' (windows are whole samples, k = round(t/T_s))");
  EXPECT_EQ(error_of("{windows: [{signal: speed, stat: max, max: 1}]}"),
            "e.yaml:6: expect.windows[0].signal: expected one of error | measured_error | sensor_error | q | q_ref | "
            "qdot | q_meas | v_meas | current | current_applied | tau_dis | tau_dis_hat | qdd_des, got 'speed'");
  EXPECT_EQ(error_of("{windows: [{signal: q, stat: median, max: 1}]}"),
            "e.yaml:6: expect.windows[0].stat: expected one of max_abs | max | min | mean | rms | final, got 'median'");
  EXPECT_EQ(error_of("{windows: [{signal: q, stat: max}]}"),
            "e.yaml:6: expect.windows[0].max: required key is missing (expected a bound: min, max or both)");
  EXPECT_EQ(error_of("{windows: {signal: q}}"),
            "e.yaml:6: expect.windows: expected a list of {signal, stat, from, to, min, max}, got a mapping");
  EXPECT_EQ(error_of("{events: {watchdog_trp: 1}}"),
            "e.yaml:6: expect.events.watchdog_trp: unknown event kind, did you mean 'watchdog_trip'? (expected an "
            "event kind of events.jsonl, [a-z][a-z0-9_]*, e.g. fault_start, watchdog_trip)");
  EXPECT_EQ(error_of("{events: {Bad-Kind: 1}}"),
            "e.yaml:6: expect.events.Bad-Kind: unknown event kind (expected an event kind of events.jsonl, "
            "[a-z][a-z0-9_]*, e.g. fault_start, watchdog_trip)");
  EXPECT_EQ(error_of("{events: {fault_start: -1}}"),
            "e.yaml:6: expect.events.fault_start: expected an integer in [0, 1000000000], got '-1'");
  EXPECT_EQ(error_of("{events: {fault_start: {min: 3, max: 1}}}"),
            "e.yaml:6: expect.events.fault_start.max: expected an integer >= min (3), got '1'");
  EXPECT_EQ(error_of("{predicted: {}}"),
            "e.yaml:6: expect.predicted: expected at least one of stable, unstable_from, segments, max_x, min_x, "
            "max_pole_modulus, got a mapping");
  EXPECT_EQ(error_of("{predicted: {unstable_from: 2}}"),
            "e.yaml:6: expect.predicted.unstable_from: expected a number in [0, 1] or null (s, the start of the "
            "first unstable segment; null = no unstable segment), got '2'");
  EXPECT_EQ(error_of("{predicted: {stabel: true}}"),
            "e.yaml:6: expect.predicted.stabel: unknown key, did you mean 'stable'? (expected one of: max_pole_modulus, "
            "max_x, min_x, segments, stable, unstable_from)");
}

TEST(ExpectCheck, WindowStatisticsByHand) {
  const auto r = rows();
  // error 0.1·0.99^k: max over k in [100, 200) at k = 100
  EXPECT_NEAR(*window_statistic(r, "error", "max_abs", 100, 200), 0.1 * std::pow(0.99, 100), 1e-15);
  EXPECT_NEAR(*window_statistic(r, "error", "final", 100, 200), 0.1 * std::pow(0.99, 199), 1e-15);
  // geometric mean: 0.1·(1 − 0.99^10)/(1 − 0.99)/10 over k = 0..9
  EXPECT_NEAR(*window_statistic(r, "error", "mean", 0, 10), 0.1 * (1 - std::pow(0.99, 10)) / 0.01 / 10, 1e-12);
  EXPECT_NEAR(*window_statistic(r, "current", "rms", 0, 10), std::sqrt(285.0 / 10.0), 1e-12);  // Σk² = 285
  EXPECT_DOUBLE_EQ(*window_statistic(r, "current", "max", 0, 1000), 9.0);
  EXPECT_DOUBLE_EQ(*window_statistic(r, "current", "min", 0, 1000), 0.0);
  EXPECT_NEAR(*window_statistic(r, "sensor_error", "mean", 0, 1000), 0.01, 1e-12);
  EXPECT_NEAR(*window_statistic(r, "measured_error", "final", 999, 1000), 0.1 * std::pow(0.99, 999) - 0.01, 1e-12);
  EXPECT_FALSE(window_statistic(r, "error", "max", 1000, 1100).has_value());
}

TEST(ExpectCheck, PassAndFailForEveryCheck) {
  struct Case {
    const char* expect;
    bool pass;
  };
  const Case cases[] = {
      {"{rms_error: {max: 0.03}}", true},
      {"{rms_error: {max: 0.01}}", false},
      {"{rms_error: {min: 0.02, max: 0.02}}", true},
      {"{overshoot_pct: {max: 10}}", false},  // null in summary.json
      {"{settling_time_2pct: {max: 10}}", false},  // missing
      {"{growth_rate: {max: -0.01}}", true},
      {"{samples: {min: 1000, max: 1000}}", true},
      {"{diverged: false}", true},
      {"{diverged: true}", false},
      {"{complete: true}", true},
      {"{classification: decaying}", true},
      {"{classification: growing}", false},
      // error at k = 600: 0.1·0.99^600 = 2.40501e-4
      {"{max_abs_error_after: {t: 0.6, max: 0.00025}}", true},
      {"{max_abs_error_after: {t: 0.6, max: 0.00024}}", false},
      {"{max_abs_current_between: {from: 0.0, to: 0.01, max: 9}}", true},
      {"{max_abs_current_between: {from: 0.0, to: 0.009, max: 7.5}}", false},  // k 0..8: max 8
      {"{windows: [{signal: sensor_error, stat: mean, from: 0.5, min: 0.0099, max: 0.0101}]}", true},
      {"{windows: [{signal: current, stat: max_abs, from: 0.5, min: 1}]}", false},
      {"{events: {fault_start: 2}}", true},
      {"{events: {fault_start: 1}}", false},
      {"{events: {fault_end: 0}}", true},  // none: zero
      {"{events: {watchdog_trip: {min: 1}}}", true},
      {"{events: {watchdog_trip: {max: 0}}}", false},
      {"{predicted: {stable: true}}", true},
      {"{predicted: {stable: false}}", false},
      {"{predicted: {unstable_from: null}}", true},
      {"{predicted: {unstable_from: 0.5}}", false},
      {"{predicted: {segments: 1}}", true},
      {"{predicted: {segments: 2}}", false},
      {"{predicted: {max_x: {min: 0.75, max: 0.75}}}", true},   // x = 1·750·1e-3
      {"{predicted: {min_x: {max: 0.7}}}", false},
      {"{predicted: {max_pole_modulus: {min: 0.99595, max: 0.99596}}}", true},  // Fig. 5: 0.9959504688
      {"{predicted: {max_pole_modulus: {max: 0.99}}}", false},
  };
  for (const Case& c : cases) {
    const auto r = check(c.expect);
    ASSERT_EQ(r.size(), 1u) << c.expect;
    EXPECT_EQ(r[0].pass, c.pass) << c.expect << ": " << r[0].expectation << " expected " << r[0].expected
                                 << " observed " << r[0].observed;
  }
  const auto r = check("{max_abs_error_after: {t: 0.6, max: 0.00025}}");
  EXPECT_EQ(r[0].expectation, "max_abs error [0.6 s, end]");
  EXPECT_EQ(r[0].expected, "<= 0.00025");
  EXPECT_EQ(r[0].observed, "0.000240501");
}

TEST(ExpectCheck, StableMeansNotDivergedAndDecaying) {
  EXPECT_TRUE(check("{stable: true}", "decaying", false)[0].pass);
  EXPECT_FALSE(check("{stable: true}", "decaying", true)[0].pass);
  EXPECT_FALSE(check("{stable: true}", "sustained", false)[0].pass);
  EXPECT_FALSE(check("{stable: false}", "sustained", false)[0].pass);  // neither
  EXPECT_TRUE(check("{stable: false}", "growing", false)[0].pass);
  EXPECT_TRUE(check("{stable: false}", "decaying", true)[0].pass);
  EXPECT_EQ(check("{stable: false}", "growing", false)[0].observed, "not diverged, growing");
}

TEST(ExpectCheck, PredictedUnstableFromASegment) {
  // J_m/4 at 0.4 s on Fig. 5: α = 4, x = 3 > 2
  const std::string faults = "faults:\n  - {kind: inertia_change, at: 0.4, inertia: 0.00075}\n";
  EXPECT_TRUE(check("{predicted: {unstable_from: 0.4}}", "decaying", false, faults)[0].pass);
  EXPECT_TRUE(check("{predicted: {unstable_from: 0.4004}}", "decaying", false, faults)[0].pass);   // within T_s/2
  EXPECT_FALSE(check("{predicted: {unstable_from: 0.4006}}", "decaying", false, faults)[0].pass);
  EXPECT_FALSE(check("{predicted: {unstable_from: null}}", "decaying", false, faults)[0].pass);
  EXPECT_TRUE(check("{predicted: {stable: false, segments: 2, max_x: {min: 3, max: 3}}}", "decaying", false, faults)[2].pass);
  EXPECT_EQ(check("{predicted: {unstable_from: 0.4}}", "decaying", false, faults)[0].observed, "0.4 s (x = 3)");
}

TEST(ExpectCheck, MissingFilesFailWithTheReason) {
  const Scenario s = with_expect("{rms_error: {max: 1}, max_abs_error_after: {t: 0.5, max: 1}, events: {fault_start: 0}}");
  Observation o;
  o.summary_error = "no summary.json";
  o.trajectory_error = "no trajectory.csv";
  o.events_error = "no events.jsonl";
  const auto r = evaluate(s, o);
  ASSERT_EQ(r.size(), 3u);
  for (const auto& x : r) EXPECT_FALSE(x.pass) << x.expectation;
  EXPECT_EQ(r[0].observed, "missing: no summary.json");
  EXPECT_EQ(r[1].observed, "missing: no trajectory.csv");
  EXPECT_EQ(r[2].observed, "missing: no events.jsonl");
}

TEST(ExpectCheck, CountEventsPerKindAndBadLines) {
  test::TempDir d;
  const std::string ev = d.str() + "/ev.jsonl", bad = d.str() + "/bad.jsonl";
  std::ofstream(ev) << "{\"k\":1,\"kind\":\"fault_start\"}\n\n{\"k\":2,\"kind\":\"fault_start\"}\n{\"kind\":\"x\"}";
  const auto n = count_events(ev);
  EXPECT_EQ(n.at("fault_start"), 2);
  EXPECT_EQ(n.at("x"), 1);  // a last line without its newline counts too
  std::ofstream(bad) << "{\"kind\":\"a\"}\n[1]\n";
  try {
    count_events(bad);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), bad + ":2: not a JSON object with a string \"kind\"");
  }
}

TEST(ExpectCheck, CountEventsStreamsABigFileAndRejectsALineOverTheBound) {
  test::TempDir d;
  const std::string ev = d.str() + "/events.jsonl";
  const std::int64_t lines = 300000;  // ≈ 30 MB
  {
    std::ofstream out(ev);
    for (std::int64_t i = 0; i < lines; ++i) {
      out << "{\"k\":" << i << ",\"stamp_ns\":0,\"source\":\"plant\",\"kind\":\"" << (i % 3 ? "fault" : "watchdog_trip")
          << "\",\"detail\":{\"note\":\"" << std::string(40, 'x') << "\"}}\n";
    }
  }
#ifndef DOBLAB_ASAN
  const bool measure = test::reset_peak_memory();
  const long base = test::peak_memory_kib();
#endif
  const auto n = count_events(ev);
#ifndef DOBLAB_ASAN
  // line by line: the 1 MiB line buffer, not the 30 MB file
  if (measure) {
    EXPECT_LT(test::peak_memory_kib() - base, 4 * 1024);
  }
#endif
  EXPECT_EQ(n.at("watchdog_trip"), lines / 3);
  EXPECT_EQ(n.at("fault"), lines - lines / 3);
  std::ofstream(ev, std::ios::app) << "{\"kind\":\"" << std::string(2 * 1024 * 1024, 'y') << "\"}\n{\"kind\":\"x\"}\n";
  try {
    count_events(ev);
    ADD_FAILURE() << "a 2 MiB line was read";
  } catch (const LineTooLong& e) {
    EXPECT_EQ(std::string(e.what()), ev + ":" + std::to_string(lines + 1) + ": a line longer than 1048576 bytes");
  }
  // observe_run passes it on (bad input, `doblab check` exits 2); other bad lines are noted
  Scenario s;
  EXPECT_THROW(observe_run(s, d.str()), LineTooLong);
  std::ofstream(ev) << "not json\n";
  const Observation o = observe_run(s, d.str());
  EXPECT_EQ(o.events_error, ev + ":1: not a JSON object with a string \"kind\"");
}
