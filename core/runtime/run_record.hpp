// RunRecord: the monitor's files in the run directory, written as the run goes (DESIGN.md §6):
// trajectory.csv (the columns and format of `simulate`), timing.csv, events.jsonl and the column
// sidecars. Rows are appended with write(2) at every flush(), so a killed monitor leaves every
// row flushed before it died; a restarted monitor (`--resume`) reopens the files:
//   resume()  reads what is there, drops a torn last line (no newline, or not parseable), cuts
//             trajectory.csv and timing.csv back to the last k both hold, and appends after it.
// A write failure throws OutputError naming the file and strerror (core/atomic_file.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/runtime/monitor_engine.hpp"

namespace doblab::runtime {

class RunRecord : public RowSink {
 public:
  RunRecord(std::string dir, int precision);
  ~RunRecord() override;
  RunRecord(const RunRecord&) = delete;
  RunRecord& operator=(const RunRecord&) = delete;

  // A new record: the files are created (truncated) with their headers.
  void create();
  // An existing record; what it holds (rows, timing, events) for MonitorEngine::restore().
  // Missing files are a fresh start (as create()). Throws OutputError if a file's header is not ours.
  struct Restored {
    std::vector<TrajectoryRow> rows;
    std::vector<MonitorEngine::TimingRow> timing;
    std::vector<nlohmann::json> events;
    std::int64_t torn_lines = 0;  // partial last lines dropped
  };
  Restored resume();

  void row(const JoinedSample& s) override;
  void event(const nlohmann::json& line) override;
  void flush();  // write(2) what is buffered

  static const char* timing_header();
  static void append_timing_line(std::string& out, const JoinedSample& s);

 private:
  void open_append();
  std::string dir_;
  int precision_;
  int traj_fd_ = -1, timing_fd_ = -1, events_fd_ = -1;
  std::string traj_buf_, timing_buf_, events_buf_;
};

}  // namespace doblab::runtime
