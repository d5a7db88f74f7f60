#include "core/runtime/run_record.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/base/atomic_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/event_log.hpp"

namespace doblab::runtime {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int err) {
  throw OutputError(path + ": " + what + ": " + std::strerror(err));
}

// A FIFO or device where a record file belongs: never opened (a FIFO would block the monitor).
[[noreturn]] void fail_not_regular(const std::string& path) {
  throw OutputError(path + ": not a regular file (a FIFO or device in the run directory?)");
}

int open_file(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot open", errno);
  return fd;
}

constexpr std::size_t kMaxCsvLine = 4096;         // a trajectory row at 17 digits is ≈ 300 bytes

void truncate_to(const std::string& path, std::uint64_t size) {
  if (::truncate(path.c_str(), static_cast<off_t>(size)) != 0) fail(path, "cannot truncate", errno);
}

bool parse_line(const std::string& line, TrajectoryRow& r) { return parse_trajectory_line(line, r); }

bool parse_line(const std::string& line, TimingRow& t) { return parse_timing_line(line, t); }

bool parse_line(const std::string& line, nlohmann::json& j) {
  j = nlohmann::json::parse(line, nullptr, false);
  return !j.is_discarded();
}

// What one pass over a record CSV found.
struct Scan {
  bool exists = false;
  std::uint64_t header_end = 0;
  std::int64_t torn = 0;
};

// One pass over a record CSV, a line at a time: the header checked, then every row parsed in
// order and handed to take(row, offset after its newline). A line that does not parse, is too
// long or does not increase k is torn when nothing follows it (a kill mid-write that happened to
// end in a newline), else an OutputError naming file:line.
template <class Row, class Take>
Scan scan_csv(const std::string& path, const char* header, Take take) {
  Scan sc;
  LineReader in(path, kMaxCsvLine);
  if (in.not_regular()) fail_not_regular(path);
  if (!in.is_open()) return sc;
  sc.exists = true;
  std::string_view line;
  std::string text;
  const LineReader::Status h = in.next(line);
  if (h == LineReader::Status::end || h == LineReader::Status::torn || line != header) {
    throw OutputError(path + ": not a record of this doblab (header '" + std::string(line) + "', expected '" + header +
                      "')");
  }
  sc.header_end = in.end_offset();
  bool bad = false, have = false;  // bad: the last line did not parse (an error unless it is the last)
  std::int64_t bad_line = 0, last_k = 0;
  std::string bad_text;
  for (LineReader::Status st; (st = in.next(line)) != LineReader::Status::end;) {
    if (bad) throw OutputError(path + ":" + std::to_string(bad_line) + ": malformed row: " + bad_text);
    if (st == LineReader::Status::torn) {
      ++sc.torn;
      break;
    }
    Row r;
    text.assign(line);
    if (st == LineReader::Status::line && parse_line(text, r) && (!have || r.k > last_k)) {
      have = true;
      last_k = r.k;
      take(r, in.end_offset());
    } else {
      bad = true;
      bad_line = in.number();
      bad_text = st == LineReader::Status::too_long ? "(longer than " + std::to_string(kMaxCsvLine) + " bytes)" : text;
    }
  }
  sc.torn += bad;
  return sc;
}

}  // namespace

const char* RunRecord::timing_header() { return timing_csv_header(); }

TimingRow RunRecord::timing_row(const JoinedSample& s) {
  TimingRow r;
  r.k = s.row.k;
  r.t = s.row.t;
  r.command_latency_us = static_cast<double>(s.command_latency_ns) / 1e3;
  r.plant_period_error_us = static_cast<double>(s.plant_period_error_ns) / 1e3;
  r.controller_period_error_us = s.has_controller ? static_cast<double>(s.controller_period_error_ns) / 1e3 : 0.0;
  r.compute_us = s.has_controller ? static_cast<double>(s.compute_ns) / 1e3 : 0.0;
  r.deadline_miss = (s.plant_flags & kFlagDeadlineMiss) != 0;
  r.watchdog = (s.plant_flags & kFlagWatchdog) != 0;
  r.late = (s.plant_flags & kFlagLate) != 0;
  r.has_controller = s.has_controller;
  return r;
}

void RunRecord::append_timing_line(std::string& out, const JoinedSample& s) { doblab::append_timing_line(out, timing_row(s)); }

RunRecord::RunRecord(std::string dir, int precision, bool with_axis)
    : dir_(std::move(dir)), precision_(precision), with_axis_(with_axis) {}

RunRecord::~RunRecord() {
  try {
    flush();
  } catch (const std::exception&) {  // a destructor does not throw; flush() by hand to see it
  }
  for (int fd : {traj_fd_, timing_fd_, events_fd_}) {
    if (fd >= 0) ::close(fd);
  }
}

void RunRecord::create() {
  const auto put = [](const std::string& path, const std::string& text) {
    const int fd = open_file(path, O_WRONLY | O_CREAT | O_TRUNC);
    write_all(fd, text.data(), text.size(), path);
    ::close(fd);
  };
  put(dir_ + "/trajectory.csv", (with_axis_ ? trajectory_header_with_axis() : std::string(trajectory_csv_header())) + "\n");
  put(dir_ + "/events.jsonl", "");
  write_json(dir_ + "/trajectory.columns.json", trajectory_columns_json(precision_, with_axis_));
  if (!with_axis_) {  // several axes: each joint's timing percentiles are in summary.json
    put(dir_ + "/timing.csv", std::string(timing_csv_header()) + "\n");
    write_json(dir_ + "/timing.columns.json", timing_columns_json());
  }
  open_append();
}

// Three passes of one line each in memory: timing.csv (its last k), trajectory.csv (the rows up to
// that k), and timing.csv again only when it holds rows past the trajectory's last one.
RunRecord::Restored RunRecord::resume() {
  Restored r;
  const std::string tp = dir_ + "/trajectory.csv", mp = dir_ + "/timing.csv", ep = dir_ + "/events.jsonl";
  if (const LineReader t(tp, 1); t.not_regular()) {
    fail_not_regular(tp);
  } else if (!t.is_open()) {
    create();
    return r;
  }
  using TimingRow = MonitorEngine::TimingRow;
  const auto start = [](auto& rows, const std::string& path, std::size_t max_line) {
    rows.path_ = path;
    rows.max_line_ = max_line;
  };
  const auto keep = [](auto& rows, const auto& row, std::uint64_t end) {
    ++rows.count_;
    rows.last_ = row;
    rows.end_ = end;
  };
  const auto timing_up_to = [&](std::int64_t k_max) {
    start(r.timing, mp, kMaxCsvLine);
    r.timing.count_ = 0;
    const Scan sc = scan_csv<TimingRow>(mp, timing_csv_header(), [&](const TimingRow& t, std::uint64_t end) {
      if (t.k <= k_max) keep(r.timing, t, end);
    });
    r.timing.begin_ = sc.header_end;
    if (r.timing.count_ == 0) r.timing.end_ = sc.header_end;
    return sc;
  };
  const Scan ms = timing_up_to(std::numeric_limits<std::int64_t>::max());
  r.torn_lines += ms.torn;
  // Both files hold the rows up to the same k (a kill between their writes leaves one longer).
  start(r.rows, tp, kMaxCsvLine);
  const bool any_timing = !r.timing.empty();
  const std::int64_t timing_last = r.timing.back().k;
  const Scan ts = scan_csv<TrajectoryRow>(tp, trajectory_csv_header(), [&](const TrajectoryRow& row, std::uint64_t end) {
    if (any_timing && row.k <= timing_last) keep(r.rows, row, end);
  });
  r.torn_lines += ts.torn;
  r.rows.begin_ = ts.header_end;
  if (r.rows.empty()) r.rows.end_ = ts.header_end;
  if (any_timing && (r.rows.empty() || r.rows.back().k < timing_last)) {
    timing_up_to(r.rows.empty() ? std::numeric_limits<std::int64_t>::min() : r.rows.back().k);
  }
  truncate_to(tp, r.rows.end_);
  if (ms.exists) {
    truncate_to(mp, r.timing.end_);
  } else {
    const std::string header = std::string(timing_csv_header()) + "\n";
    const int fd = open_file(mp, O_WRONLY | O_CREAT | O_TRUNC);
    write_all(fd, header.data(), header.size(), mp);
    ::close(fd);
  }
  // events.jsonl: a line that does not parse is skipped (only a kill mid-line makes one) but
  // kept in the file; the unterminated tail is cut.
  start(r.events, ep, kMaxEventLine);
  LineReader in(ep, kMaxEventLine);
  if (in.not_regular()) fail_not_regular(ep);
  if (in.is_open()) {
    std::string_view line;
    std::string text;
    nlohmann::json j;
    for (LineReader::Status st; (st = in.next(line)) != LineReader::Status::end;) {
      text.assign(line);
      if (st == LineReader::Status::line && parse_line(text, j)) {
        keep(r.events, j, in.end_offset());
      } else {
        ++r.torn_lines;
        if (st != LineReader::Status::torn) r.events.end_ = in.end_offset();
      }
    }
    truncate_to(ep, r.events.end_);
  }
  open_append();
  return r;
}

template <class Row>
void RowsOnDisk<Row>::for_each(const std::function<void(const Row&)>& f) const {
  if (end_ == begin_) return;
  LineReader in(path_, max_line_);
  const auto changed = [&](const std::string& what) {
    throw OutputError(path_ + ":" + std::to_string(in.number()) + ": " + what + " since the record was resumed");
  };
  std::string_view line;
  std::string text;
  std::size_t n = 0;
  while (in.end_offset() < end_) {
    const LineReader::Status st = in.next(line);
    if (st == LineReader::Status::end) changed("cut");
    if (in.begin_offset() < begin_) continue;  // the header
    Row row;
    text.assign(line);
    if (st == LineReader::Status::line && parse_line(text, row)) {
      f(row);
      ++n;
    } else if (!std::is_same_v<Row, nlohmann::json>) {  // events.jsonl keeps the lines that do not parse
      changed("changed");
    }
  }
  if (n != count_) changed("changed");
}

template class RowsOnDisk<TrajectoryRow>;
template class RowsOnDisk<MonitorEngine::TimingRow>;
template class RowsOnDisk<nlohmann::json>;

void RunRecord::open_append() {
  traj_fd_ = open_file(dir_ + "/trajectory.csv", O_WRONLY | O_APPEND);
  if (!with_axis_) timing_fd_ = open_file(dir_ + "/timing.csv", O_WRONLY | O_APPEND);
  events_fd_ = open_file(dir_ + "/events.jsonl", O_WRONLY | O_APPEND | O_CREAT);
}

void RunRecord::row(const JoinedSample& s) {
  if (with_axis_) return row_of(0, s);
  append_trajectory_line(traj_buf_, s.row, precision_);
  append_timing_line(timing_buf_, s);
}

void RunRecord::row_of(std::size_t axis, const JoinedSample& s) {
  append_trajectory_line(traj_buf_, s.row, precision_, axis);
}

void RunRecord::event(const nlohmann::json& line) {
  events_buf_ += line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  events_buf_ += '\n';
  flush();  // events are rare and what a person looks for after a crash
}

void RunRecord::flush() {
  // timing first: a kill between the two writes leaves timing.csv longer, and resume() cuts it
  const auto out = [](int fd, std::string& buf, const std::string& path) {
    if (fd < 0 || buf.empty()) return;
    struct stat st {};
    const bool sized = ::fstat(fd, &st) == 0;
    try {
      write_all(fd, buf.data(), buf.size(), path);
    } catch (const OutputError&) {
      // A full disk mid-buffer: the file goes back to its last whole line (resume and the
      // dashboard read whole rows), and the error still ends the run with exit 1.
      if (sized && ::ftruncate(fd, st.st_size) != 0) {
      }
      throw;
    }
    buf.clear();
  };
  out(timing_fd_, timing_buf_, dir_ + "/timing.csv");
  out(traj_fd_, traj_buf_, dir_ + "/trajectory.csv");
  out(events_fd_, events_buf_, dir_ + "/events.jsonl");
}

}  // namespace doblab::runtime
