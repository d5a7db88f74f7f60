// RunRecord: the monitor's files in the run directory, written as the run goes (docs/design.md §6):
// trajectory.csv (the columns and format of `simulate`), timing.csv, events.jsonl and the column
// sidecars. Rows are appended with write(2) at every flush(), so a killed monitor leaves every
// row flushed before it died; a restarted monitor (`--resume`) reopens the files:
//   resume()  reads what is there line by line, drops a torn last line (no newline, or not
//             parseable), cuts trajectory.csv and timing.csv back to the last k both hold, and
//             appends after it. It holds one line at a time, never the files: what it returns
//             reads the kept rows again from disk when visited (O(1) memory per row).
// A write failure throws OutputError naming the file and strerror (core/base/atomic_file.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "core/runtime/monitor_engine.hpp"

namespace doblab::runtime {

// Rows of one record file that resume() has checked and cut (bytes up to `end` of `path`): the
// count and the last row in memory, the rest read again line by line by for_each().
template <class Row>
class RowsOnDisk {
 public:
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const Row& back() const { return last_; }
  // Every row in file order; throws OutputError if the file no longer holds what resume() saw.
  void for_each(const std::function<void(const Row&)>& f) const;

 private:
  friend class RunRecord;
  std::string path_;
  std::size_t max_line_ = 0;
  std::uint64_t begin_ = 0, end_ = 0;  // the rows' bytes (after the header)
  std::size_t count_ = 0;
  Row last_{};
};

class RunRecord : public RowSink {
 public:
  // `with_axis`: a robot's record (docs/design.md §12): trajectory.csv with its axis column, rows
  // by k then axis (row_of), and no timing.csv (each joint's timing is in summary.json).
  RunRecord(std::string dir, int precision, bool with_axis = false);
  ~RunRecord() override;
  RunRecord(const RunRecord&) = delete;
  RunRecord& operator=(const RunRecord&) = delete;

  // A new record: the files are created (truncated) with their headers.
  void create();
  // An existing record; what it holds (rows, timing, events) for MonitorEngine::restore().
  // Missing files are a fresh start (as create()). Throws OutputError if a file's header is not ours.
  struct Restored {
    RowsOnDisk<TrajectoryRow> rows;
    RowsOnDisk<MonitorEngine::TimingRow> timing;
    RowsOnDisk<nlohmann::json> events;  // the lines that parse (one that does not is skipped)
    std::int64_t torn_lines = 0;  // partial last lines dropped
  };
  Restored resume();

  void row(const JoinedSample& s) override;
  void row_of(std::size_t axis, const JoinedSample& s);  // with_axis
  void event(const nlohmann::json& line) override;
  void flush();  // write(2) what is buffered

  static const char* timing_header();
  static TimingRow timing_row(const JoinedSample& s);
  static void append_timing_line(std::string& out, const JoinedSample& s);

 private:
  void open_append();
  std::string dir_;
  int precision_;
  bool with_axis_;
  int traj_fd_ = -1, timing_fd_ = -1, events_fd_ = -1;
  std::string traj_buf_, timing_buf_, events_buf_;
};

}  // namespace doblab::runtime
