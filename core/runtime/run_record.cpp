#include "core/runtime/run_record.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/run_output.hpp"

namespace doblab::runtime {

namespace {

const char* kTimingHeader =
    "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,watchdog,late,"
    "controller_sample";

[[noreturn]] void fail(const std::string& path, const std::string& what, int err) {
  throw OutputError(path + ": " + what + ": " + std::strerror(err));
}

int open_file(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot open", errno);
  return fd;
}

// The whole file, or nullopt-like empty with `exists` false.
bool read_all(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

// Complete lines of `text` after the header: [begin, end) offsets of each line without its
// newline; a last segment without a newline is torn (counted, not returned).
struct Lines {
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  std::size_t header_end = 0;  // offset after the header's newline
  bool torn = false;
};

Lines split(const std::string& path, const std::string& text, const char* header) {
  Lines l;
  const std::size_t nl = text.find('\n');
  if (nl == std::string::npos || text.compare(0, nl, header) != 0) {
    throw OutputError(path + ": not a record of this doblab (header '" + text.substr(0, std::min(nl, text.size())) +
                      "', expected '" + header + "')");
  }
  l.header_end = nl + 1;
  std::size_t at = l.header_end;
  while (at < text.size()) {
    const std::size_t e = text.find('\n', at);
    if (e == std::string::npos) {
      l.torn = true;
      break;
    }
    l.spans.emplace_back(at, e);
    at = e + 1;
  }
  return l;
}

void truncate_to(const std::string& path, std::size_t size) {
  if (::truncate(path.c_str(), static_cast<off_t>(size)) != 0) fail(path, "cannot truncate", errno);
}

bool parse_row(const std::string& line, TrajectoryRow& r) {
  long long k = 0;
  int used = 0;
  const int n = std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf%n", &k, &r.t, &r.q_ref,
                            &r.q, &r.qdot, &r.current, &r.tau_dis, &r.tau_dis_hat, &r.current_applied, &r.qdd_des,
                            &r.q_meas, &r.v_meas, &used);
  r.k = k;
  return n == 12 && static_cast<std::size_t>(used) == line.size();
}

bool parse_timing(const std::string& line, MonitorEngine::TimingRow& t) {
  long long k = 0;
  double time = 0.0;
  int miss = 0, wd = 0, late = 0, ctrl = 1, used = 0;
  const int n = std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%d,%d,%d,%d%n", &k, &time, &t.command_latency_us,
                            &t.plant_period_error_us, &t.controller_period_error_us, &t.compute_us, &miss, &wd, &late,
                            &ctrl, &used);
  t.k = k;
  t.deadline_miss = miss != 0;
  t.watchdog = wd != 0;
  t.late = late != 0;
  t.has_controller = ctrl != 0;
  return n == 10 && static_cast<std::size_t>(used) == line.size();
}

}  // namespace

const char* RunRecord::timing_header() { return kTimingHeader; }

void RunRecord::append_timing_line(std::string& out, const JoinedSample& s) {
  char line[256];
  const int n = std::snprintf(
      line, sizeof line, "%lld,%.9g,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,%d\n", static_cast<long long>(s.row.k), s.row.t,
      static_cast<double>(s.command_latency_ns) / 1e3, static_cast<double>(s.plant_period_error_ns) / 1e3,
      s.has_controller ? static_cast<double>(s.controller_period_error_ns) / 1e3 : 0.0,
      s.has_controller ? static_cast<double>(s.compute_ns) / 1e3 : 0.0, (s.plant_flags & kFlagDeadlineMiss) ? 1 : 0,
      (s.plant_flags & kFlagWatchdog) ? 1 : 0, (s.plant_flags & kFlagLate) ? 1 : 0, s.has_controller ? 1 : 0);
  out.append(line, static_cast<std::size_t>(n));
}

RunRecord::RunRecord(std::string dir, int precision) : dir_(std::move(dir)), precision_(precision) {}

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
  put(dir_ + "/trajectory.csv", std::string(trajectory_csv_header()) + "\n");
  put(dir_ + "/timing.csv", std::string(kTimingHeader) + "\n");
  put(dir_ + "/events.jsonl", "");
  write_json(dir_ + "/trajectory.columns.json", trajectory_columns_json(precision_));
  write_json(dir_ + "/timing.columns.json", timing_columns_json());
  open_append();
}

RunRecord::Restored RunRecord::resume() {
  Restored r;
  const std::string tp = dir_ + "/trajectory.csv", mp = dir_ + "/timing.csv", ep = dir_ + "/events.jsonl";
  std::string traj, timing, events;
  if (!read_all(tp, traj)) {
    create();
    return r;
  }
  const Lines tl = split(tp, traj, trajectory_csv_header());
  r.torn_lines += tl.torn;
  std::vector<std::size_t> traj_end;  // offset after each kept row's newline
  for (std::size_t i = 0; i < tl.spans.size(); ++i) {
    TrajectoryRow row;
    const auto [a, b] = tl.spans[i];
    if (!parse_row(traj.substr(a, b - a), row) || (!r.rows.empty() && row.k <= r.rows.back().k)) {
      if (i + 1 == tl.spans.size()) {  // a torn write that happened to end in a newline
        ++r.torn_lines;
        break;
      }
      throw OutputError(tp + ":" + std::to_string(i + 2) + ": malformed row: " + traj.substr(a, b - a));
    }
    r.rows.push_back(row);
    traj_end.push_back(b + 1);
  }
  std::vector<std::size_t> timing_end;
  if (read_all(mp, timing)) {
    const Lines ml = split(mp, timing, kTimingHeader);
    r.torn_lines += ml.torn;
    for (std::size_t i = 0; i < ml.spans.size(); ++i) {
      MonitorEngine::TimingRow t;
      const auto [a, b] = ml.spans[i];
      if (!parse_timing(timing.substr(a, b - a), t)) {
        if (i + 1 == ml.spans.size()) {
          ++r.torn_lines;
          break;
        }
        throw OutputError(mp + ":" + std::to_string(i + 2) + ": malformed row: " + timing.substr(a, b - a));
      }
      r.timing.push_back(t);
      timing_end.push_back(b + 1);
    }
  }
  // Both files hold the rows up to the same k (a kill between their writes leaves one longer).
  while (!r.rows.empty() && !r.timing.empty() && r.rows.back().k > r.timing.back().k) {
    r.rows.pop_back();
    traj_end.pop_back();
  }
  if (r.timing.empty()) {
    r.rows.clear();
    traj_end.clear();
  }
  while (!r.timing.empty() && (r.rows.empty() || r.timing.back().k > r.rows.back().k)) {
    r.timing.pop_back();
    timing_end.pop_back();
  }
  truncate_to(tp, traj_end.empty() ? tl.header_end : traj_end.back());
  if (!timing.empty()) {
    truncate_to(mp, timing_end.empty() ? timing.find('\n') + 1 : timing_end.back());
  } else {
    const std::string header = std::string(kTimingHeader) + "\n";
    const int fd = open_file(mp, O_WRONLY | O_CREAT | O_TRUNC);
    write_all(fd, header.data(), header.size(), mp);
    ::close(fd);
  }
  if (read_all(ep, events)) {
    std::size_t at = 0, kept = 0;
    while (at < events.size()) {
      const std::size_t e = events.find('\n', at);
      if (e == std::string::npos) {
        ++r.torn_lines;
        break;
      }
      auto j = nlohmann::json::parse(events.substr(at, e - at), nullptr, false);
      if (j.is_discarded()) {
        ++r.torn_lines;  // only a kill mid-line makes one; the rest is kept
      } else {
        r.events.push_back(std::move(j));
      }
      kept = e + 1;
      at = e + 1;
    }
    truncate_to(ep, kept);
  }
  open_append();
  return r;
}

void RunRecord::open_append() {
  traj_fd_ = open_file(dir_ + "/trajectory.csv", O_WRONLY | O_APPEND);
  timing_fd_ = open_file(dir_ + "/timing.csv", O_WRONLY | O_APPEND);
  events_fd_ = open_file(dir_ + "/events.jsonl", O_WRONLY | O_APPEND | O_CREAT);
}

void RunRecord::row(const JoinedSample& s) {
  append_trajectory_line(traj_buf_, s.row, precision_);
  append_timing_line(timing_buf_, s);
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
    write_all(fd, buf.data(), buf.size(), path);
    buf.clear();
  };
  out(timing_fd_, timing_buf_, dir_ + "/timing.csv");
  out(traj_fd_, traj_buf_, dir_ + "/trajectory.csv");
  out(events_fd_, events_buf_, dir_ + "/events.jsonl");
}

}  // namespace doblab::runtime
