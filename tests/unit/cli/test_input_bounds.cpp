// Bad input at the CLI boundary is named and exits 2 (it was accepted, ignored or exit 0):
// a sweep whose every point is invalid, empty --only items, a domain written as 1.8e2, --settle
// without --measured or beyond the run, and a --measured record with a gap in k.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::test;

namespace {
CommandResult cli_run(const std::string& args) { return run_command(doblab_bin() + " " + args + " 2>&1"); }
// A 500-sample record of `doblab simulate` (Fig. 6, 0.05 s) in `dir`.
void simulate_into(const TempDir& dir) {
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + dir.str()).exit_code, 0);
}
std::string dashboard_on(const std::string& dir) { return "dashboard " + dir + " --http 127.0.0.1:0 --timeout 1"; }
// `doblab ARGS` exits 2 and says `text`.
void expect_exit2(const std::string& args, const std::string& text) {
  const auto r = cli_run(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(text), std::string::npos) << args << "\n" << r.output;
}
}  // namespace

TEST(CliInputBounds, ASweepWithEveryPointInvalidExitsTwo) {
  TempDir out;
  expect_exit2("sweep " + paper("fig6_regulation.yaml") + " --grid controller.alpha=-1:-0.5:2 --observe none --out " + out.str(),
               "every one of the 2 points is invalid");
}

TEST(CliInputBounds, ListsAndNumbersAreWhole) {
  expect_exit2("bench --only lockstep,,realtime", "--only: an empty item in 'lockstep,,realtime'");
  expect_exit2("bench --only lockstep,", "--only: an empty item in 'lockstep,'");
  expect_exit2("runs --domain 1.8e2", "--domain: expected a whole number 0..232, got '1.8e2'");
}

TEST(CliInputBounds, SettleIsForMeasuredAndWithinTheRun) {
  TempDir run;
  simulate_into(run);
  expect_exit2("analyze " + paper("fig6_regulation.yaml") + " --settle 0.01", "--settle applies to --measured RUN_DIR only");
  expect_exit2("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str() + " --settle 1e300", "--settle must be in [0, 0.05] s");
}

TEST(CliInputBounds, MeasuredRefusesARecordWithAGapInK) {
  TempDir run;
  simulate_into(run);
  std::string text = read_text(run.str() + "/trajectory.csv");
  std::size_t at = 0;
  for (int line = 0; line < 101; ++line) at = text.find('\n', at) + 1;  // after the header and rows k 0..99
  std::size_t end = at;
  for (int line = 0; line < 50; ++line) end = text.find('\n', end) + 1;  // rows k 100..149 removed
  text.erase(at, end - at);
  std::ofstream(run.str() + "/trajectory.csv") << text;
  expect_exit2("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str(), "trajectory.csv: row 101 has k 150, expected 100 (a gap");
}

// A summary.json nested 300 000 levels deep crashed the dashboard and plot (stack overflow in
// the parser); a wrong-typed or out-of-range `samples` gave a raw json type_error or an
// allocation failure in analyze --latency-from. Each now exits 2 naming the file.
TEST(CliInputBounds, SummaryJsonIsBoundedAndTyped) {
  TempDir run;
  simulate_into(run);
  const std::string summary = run.str() + "/summary.json", good = read_text(summary);
  std::ofstream(summary) << "{\"a\":" << std::string(300000, '[') << std::string(300000, ']') << "}";
  for (const std::string& cmd : {dashboard_on(run.str()), "plot " + run.str() + " --out " + run.str() + "/p.png"}) {
    expect_exit2(cmd, summary + ": nested deeper than 64 levels");
  }
  const std::string analyze = "analyze " + run.str() + "/scenario.resolved.yaml --latency-from " + run.str();
  std::string text = good;
  text.replace(text.find("\"samples\":"), 10, "\"samples\":\"x\",\"was\":");
  std::ofstream(summary) << text;
  expect_exit2(analyze, summary + ": samples: expected a whole number, got \"x\"");
  text = good;
  text.replace(text.find("\"samples\":"), 10, "\"samples\":1e12,\"was\":");
  std::ofstream(summary) << text;
  expect_exit2(analyze, summary + ": samples: expected 0..500 (the run's scenario), got 1000000000000");
}

// Accepted input with no undefined behaviour: a DOb bandwidth of 1e-308 rad/s made the α scan
// reach inf (an inf→int conversion, caught by UBSan in the sanitizer leg); a record row with
// k = -9.2e18 overflowed the dashboard's gap count. The scan is finite; the row is named.
TEST(CliInputBounds, ExtremeAcceptedValuesStayDefined) {
  const auto r = cli_run("analyze " + paper("fig6_regulation.yaml") + " --set controller.dob.bandwidth=1e-308");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("runtime error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stable α:"), std::string::npos) << r.output;
  TempDir run;
  simulate_into(run);
  std::string text = read_text(run.str() + "/trajectory.csv");
  const auto row = text.find('\n', text.find('\n') + 1) + 1;  // the second data row
  text.replace(row, text.find(',', row) - row, "-9.2e18");
  std::ofstream(run.str() + "/trajectory.csv") << text;
  expect_exit2(dashboard_on(run.str()), run.str() + "/trajectory.csv: data row 2: k is not a sample index");
}

// A position delay beyond the structural core with a long loop delay is one dense
// eigenproblem: 50.5 + 400 samples ran more than 100 s; now refused at once with the reason.
TEST(CliInputBounds, ADenseAnalysisBeyondItsBoundIsRefusedAtOnce) {
  expect_exit2("analyze " + paper("fig6_regulation.yaml") +
                         " --set 'plant.sensor.position_delay={samples: 50, fraction: 0.5}' --set network.state_delay.samples=400", "one dense eigenproblem of 458 states per stability test");
}

// A NUL inside a CSV field ended the number there and the rest was silently dropped: the
// dashboard's reader and analyze --measured now name the row.
TEST(CliInputBounds, ANulInACsvFieldIsNoNumber) {
  TempDir run;
  simulate_into(run);
  std::string text = read_text(run.str() + "/trajectory.csv");
  const auto row = text.find('\n', text.find('\n') + 1) + 1;  // the second data row
  const auto last_field = text.rfind(',', text.find('\n', row)) + 1;
  text.insert(last_field + 1, std::string("\0", 1) + "9");
  std::ofstream(run.str() + "/trajectory.csv", std::ios::binary) << text;
  expect_exit2(dashboard_on(run.str()), "trajectory.csv:3: column 'v_meas': expected a number");
  expect_exit2("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str(), "trajectory.csv: malformed row: 1,");
}

// plot said "is python3-matplotlib installed?" whatever failed: an output directory that does
// not exist is now a usage error, and a failing script is reported by what it is (matplotlib
// imports here, so the script's own messages say why).
TEST(CliInputBounds, PlotNamesWhatFailed) {
  TempDir run;
  simulate_into(run);
  const auto r = cli_run("plot " + run.str() + " --out " + run.str() + "/no/such/dir/p.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(run.str() + "/no/such/dir is not a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("is python3-matplotlib installed"), std::string::npos) << r.output;
}

// A sparse trajectory.csv (holes read as NUL bytes, one endless line) took the dashboard 43 s and
// 6.3 GB at 2 GB before it refused; lines are now read through a 64 KiB buffer.
TEST(CliInputBounds, ASparseRecordIsRefusedAtItsFirstLongLine) {
  TempDir run;
  simulate_into(run);
  const std::string traj = run.str() + "/trajectory.csv";
  ASSERT_EQ(::truncate(traj.c_str(), 256 << 20), 0);  // 256 MiB, nearly all of it a hole
  expect_exit2(dashboard_on(run.str()), traj + ":502: a line of more than 65536 bytes");
}
