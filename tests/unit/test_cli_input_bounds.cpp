// Bad input at the CLI boundary is named and exits 2 (it was accepted, ignored or exit 0):
// a sweep whose every point is invalid, empty --only items, a domain written as 1.8e2, --settle
// without --measured or beyond the run, and a --measured record with a gap in k.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "test_support.hpp"

using namespace doblab;
using namespace doblab::test;

namespace {
CommandResult cli_run(const std::string& args) { return run_command(doblab_bin() + " " + args + " 2>&1"); }
}  // namespace

TEST(CliInputBounds, ASweepWithEveryPointInvalidExitsTwo) {
  TempDir out;
  const auto r = cli_run("sweep " + paper("fig6_regulation.yaml") + " --grid controller.alpha=-1:-0.5:2 --observe none --out " +
                        out.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("every one of the 2 points is invalid"), std::string::npos) << r.output;
}

TEST(CliInputBounds, ListsAndNumbersAreWhole) {
  auto r = cli_run("bench --only lockstep,,realtime");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--only: an empty item in 'lockstep,,realtime'"), std::string::npos) << r.output;
  r = cli_run("bench --only lockstep,");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = cli_run("runs --domain 1.8e2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--domain: expected a whole number 0..232, got '1.8e2'"), std::string::npos) << r.output;
}

TEST(CliInputBounds, SettleIsForMeasuredAndWithinTheRun) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  auto r = cli_run("analyze " + paper("fig6_regulation.yaml") + " --settle 0.01");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--settle applies to --measured RUN_DIR only"), std::string::npos) << r.output;
  r = cli_run("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str() + " --settle 1e300");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--settle must be in [0, 0.05] s"), std::string::npos) << r.output;
}

TEST(CliInputBounds, MeasuredRefusesARecordWithAGapInK) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  std::string text = read_text(run.str() + "/trajectory.csv");
  std::size_t at = 0;
  for (int line = 0; line < 101; ++line) at = text.find('\n', at) + 1;  // after the header and rows k 0..99
  std::size_t end = at;
  for (int line = 0; line < 50; ++line) end = text.find('\n', end) + 1;  // rows k 100..149 removed
  text.erase(at, end - at);
  std::ofstream(run.str() + "/trajectory.csv") << text;
  const auto r = cli_run("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("trajectory.csv: row 101 has k 150, expected 100 (a gap"), std::string::npos) << r.output;
}

// A summary.json nested 300 000 levels deep crashed the dashboard and plot (stack overflow in
// the parser); a wrong-typed or out-of-range `samples` gave a raw json type_error or an
// allocation failure in analyze --latency-from. Each now exits 2 naming the file.
TEST(CliInputBounds, SummaryJsonIsBoundedAndTyped) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  const std::string summary = run.str() + "/summary.json", good = read_text(summary);
  std::ofstream(summary) << "{\"a\":" << std::string(300000, '[') << std::string(300000, ']') << "}";
  for (const std::string& cmd : {"dashboard " + run.str() + " --http 127.0.0.1:0 --timeout 1",
                                "plot " + run.str() + " --out " + run.str() + "/p.png"}) {
    const auto r = cli_run(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(summary + ": nested deeper than 64 levels"), std::string::npos) << r.output;
  }
  const std::string analyze = "analyze " + run.str() + "/scenario.resolved.yaml --latency-from " + run.str();
  std::string text = good;
  text.replace(text.find("\"samples\":"), 10, "\"samples\":\"x\",\"was\":");
  std::ofstream(summary) << text;
  auto r = cli_run(analyze);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(summary + ": samples: expected a whole number, got \"x\""), std::string::npos) << r.output;
  text = good;
  text.replace(text.find("\"samples\":"), 10, "\"samples\":1e12,\"was\":");
  std::ofstream(summary) << text;
  r = cli_run(analyze);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(summary + ": samples: expected 0..500 (the run's scenario), got 1000000000000"),
            std::string::npos) << r.output;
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
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  std::string text = read_text(run.str() + "/trajectory.csv");
  const auto row = text.find('\n', text.find('\n') + 1) + 1;  // the second data row
  text.replace(row, text.find(',', row) - row, "-9.2e18");
  std::ofstream(run.str() + "/trajectory.csv") << text;
  const auto d = cli_run("dashboard " + run.str() + " --http 127.0.0.1:0 --timeout 1");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find(run.str() + "/trajectory.csv: data row 2: k is not a sample index"), std::string::npos) << d.output;
}

// A position delay beyond the structural core with a long loop delay is one dense
// eigenproblem: 50.5 + 400 samples ran more than 100 s; now refused at once with the reason.
TEST(CliInputBounds, ADenseAnalysisBeyondItsBoundIsRefusedAtOnce) {
  const auto r = cli_run("analyze " + paper("fig6_regulation.yaml") +
                         " --set 'plant.sensor.position_delay={samples: 50, fraction: 0.5}' --set network.state_delay.samples=400");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("one dense eigenproblem of 458 states per stability test"), std::string::npos) << r.output;
}

// A NUL inside a CSV field ended the number there and the rest was silently dropped: the
// dashboard's reader and analyze --measured now name the row.
TEST(CliInputBounds, ANulInACsvFieldIsNoNumber) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  std::string text = read_text(run.str() + "/trajectory.csv");
  const auto row = text.find('\n', text.find('\n') + 1) + 1;  // the second data row
  const auto last_field = text.rfind(',', text.find('\n', row)) + 1;
  text.insert(last_field + 1, std::string("\0", 1) + "9");
  std::ofstream(run.str() + "/trajectory.csv", std::ios::binary) << text;
  const auto d = cli_run("dashboard " + run.str() + " --http 127.0.0.1:0 --timeout 1");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find("trajectory.csv:3: column 'v_meas': expected a number"), std::string::npos) << d.output;
  const auto m = cli_run("analyze " + run.str() + "/scenario.resolved.yaml --measured " + run.str());
  EXPECT_EQ(m.exit_code, 2) << m.output;
  EXPECT_NE(m.output.find("trajectory.csv: malformed row: 1,"), std::string::npos) << m.output;
}

// plot said "is python3-matplotlib installed?" whatever failed: an output directory that does
// not exist is now a usage error, and a failing script is reported by what it is (matplotlib
// imports here, so the script's own messages say why).
TEST(CliInputBounds, PlotNamesWhatFailed) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  const auto r = cli_run("plot " + run.str() + " --out " + run.str() + "/no/such/dir/p.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(run.str() + "/no/such/dir is not a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("is python3-matplotlib installed"), std::string::npos) << r.output;
}

// A sparse trajectory.csv (holes read as NUL bytes, one endless line) took the dashboard 43 s and
// 6.3 GB at 2 GB before it refused; lines are now read through a 64 KiB buffer.
TEST(CliInputBounds, ASparseRecordIsRefusedAtItsFirstLongLine) {
  TempDir run;
  ASSERT_EQ(cli_run("simulate " + paper("fig6_regulation.yaml") + " --set duration=0.05 --out " + run.str()).exit_code, 0);
  const std::string traj = run.str() + "/trajectory.csv";
  ASSERT_EQ(::truncate(traj.c_str(), 256 << 20), 0);  // 256 MiB, nearly all of it a hole
  const auto d = cli_run("dashboard " + run.str() + " --http 127.0.0.1:0 --timeout 1");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find(traj + ":502: a line of more than 65536 bytes"), std::string::npos) << d.output;
}
