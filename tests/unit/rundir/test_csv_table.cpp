// The run directory's one line reader (core/rundir/csv_table.hpp) and its column table
// (core/rundir/columns.hpp): columns by name, numbers per field, blank lines skipped, every
// malformed line named by file and line, bounded lines, FIFOs refused; the writers' headers and
// sidecars made from the same table.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>

#include "core/rundir/columns.hpp"
#include "core/rundir/csv_table.hpp"
#include "core/rundir/run_output.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using doblab::test::TempDir;

namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string error_of(const std::function<void()>& f) { return test::error_of<RunDirError>(f); }

}  // namespace

TEST(CsvTable, RowsByColumnNameWithNaNForEmptyFieldsAndBlankLinesSkipped) {
  TempDir d;
  const std::string p = d.str() + "/t.csv";
  write(p, "k,t,q\n0,0,1.5\n\n1,1e-4,\n2,2e-4,nan\r\n");
  int cq = -1;
  std::vector<std::pair<std::size_t, double>> q;
  for_each_csv_row(p, {column::k, column::q}, [&](const CsvHeader& h) { cq = h.col(column::q); },
                   [&](std::size_t line, const std::vector<double>& f) { q.emplace_back(line, f[static_cast<std::size_t>(cq)]); });
  ASSERT_EQ(cq, 2);
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0].first, 2u);
  EXPECT_EQ(q[0].second, 1.5);
  EXPECT_EQ(q[1].first, 4u);  // the blank line 3 is skipped, the numbering is the file's
  EXPECT_TRUE(std::isnan(q[1].second));
  EXPECT_TRUE(std::isnan(q[2].second));
}

TEST(CsvTable, EveryMalformedLineIsNamedByFileAndLine) {
  TempDir d;
  const std::string p = d.str() + "/t.csv";
  const auto none = [](const CsvHeader&) {};
  const auto ignore = [](std::size_t, const std::vector<double>&) {};
  write(p, "k,t\n0,0\n1,x1\n");
  EXPECT_EQ(error_of([&] { for_each_csv_row(p, {column::k}, none, ignore); }),
            p + ":3: column 't': expected a number, got 'x1'");
  write(p, "k,t\n0,0,7\n");
  EXPECT_EQ(error_of([&] { for_each_csv_row(p, {column::k}, none, ignore); }), p + ":2: expected 2 fields, got 3");
  write(p, "k,t\n");
  EXPECT_EQ(error_of([&] { for_each_csv_row(p, {column::command_latency_us}, none, ignore); }),
            p + ":1: header has no column 'command_latency_us'");
  write(p, "");
  EXPECT_EQ(error_of([&] { for_each_csv_row(p, {}, none, ignore); }), p + ":1: empty file (expected a header row)");
  write(p, "k\n" + std::string(kMaxRunDirLine + 10, '1') + "\n");
  EXPECT_EQ(error_of([&] { for_each_csv_row(p, {}, none, ignore); }),
            p + ":2: a line of more than " + std::to_string(kMaxRunDirLine) + " bytes");
  const std::string fifo = d.str() + "/fifo.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { for_each_csv_row(fifo, {}, none, ignore); }).find("fifo.csv: is a FIFO"), std::string::npos);
}

TEST(CsvTable, JsonLinesObjectByObjectAndAnAbsentFileHasNone) {
  TempDir d;
  const std::string p = d.str() + "/events.jsonl";
  int n = 0;
  for_each_jsonl_object(p, [&](std::size_t, nlohmann::json&) { ++n; });
  EXPECT_EQ(n, 0);
  write(p, "{\"k\":3}\n\n{\"k\":5}\n[1]\n");
  std::vector<std::int64_t> ks;
  EXPECT_EQ(error_of([&] { for_each_jsonl_object(p, [&](std::size_t, nlohmann::json& j) { ks.push_back(j["k"]); }); }),
            p + ":4: not a JSON object");
  EXPECT_EQ(ks, (std::vector<std::int64_t>{3, 5}));
}

// The headers the writers put out and the sidecars list the same columns, from one table.
TEST(Columns, HeadersAndSidecarsComeFromOneTable) {
  EXPECT_STREQ(trajectory_csv_header(), "k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,current_applied,qdd_des,q_meas,v_meas");
  EXPECT_STREQ(timing_csv_header(),
               "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,"
               "watchdog,late,controller_sample");
  const auto tj = trajectory_columns_json(17)["columns"];
  ASSERT_EQ(tj.size(), kTrajectoryColumns.size());
  for (std::size_t i = 0; i < tj.size(); ++i) EXPECT_EQ(tj[i]["name"], kTrajectoryColumns[i].name);
  const auto mj = timing_columns_json()["columns"];
  ASSERT_EQ(mj.size(), kTimingColumns.size());
  EXPECT_EQ(mj[2]["unit"], "us");
  // A timing row written and parsed back is the same row, byte for byte on the way out.
  TimingRow r;
  r.k = 42;
  r.t = 0.0042;
  r.command_latency_us = 123.456;
  r.compute_us = 7.5;
  r.late = true;
  r.has_controller = false;
  std::string line;
  append_timing_line(line, r);
  EXPECT_EQ(line, "42,0.0042,123.456,0.000,0.000,7.500,0,0,1,0\n");
  TimingRow back;
  ASSERT_TRUE(parse_timing_line(line.substr(0, line.size() - 1), back));
  EXPECT_EQ(back.k, 42);
  EXPECT_DOUBLE_EQ(back.command_latency_us, 123.456);
  EXPECT_TRUE(back.late);
  EXPECT_FALSE(back.has_controller);
}
