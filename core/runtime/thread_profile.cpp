#include "core/runtime/thread_profile.hpp"

#include "core/runtime/clock.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace doblab::runtime {

namespace {

// /proc/self/task/TID/stat: "tid (comm) state ppid …", utime and stime the 14th and 15th fields;
// comm may hold spaces and parentheses, so the fields are counted after its last ')'.
bool read_stat(const std::string& dir, ThreadSample& t) {
  std::ifstream f(dir + "/stat");
  std::string line;
  if (!std::getline(f, line)) return false;
  const auto open = line.find('('), close = line.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return false;
  t.name = line.substr(open + 1, close - open - 1);
  std::istringstream rest(line.substr(close + 1));
  std::string field;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) t.user_ticks = std::stoll(field);
    if (i == 15) t.kernel_ticks = std::stoll(field);
  }
  return static_cast<bool>(rest);
}

// schedstat: "run_ns wait_ns timeslices".
bool read_schedstat(const std::string& dir, ThreadSample& t) {
  std::ifstream f(dir + "/schedstat");
  return static_cast<bool>(f >> t.run_ns >> t.wait_ns);
}

void read_switches(const std::string& dir, ThreadSample& t) {
  std::ifstream f(dir + "/status");
  for (std::string line; std::getline(f, line);) {
    const auto value = [&] { return std::stoll(line.substr(line.find(':') + 1)); };
    if (line.rfind("voluntary_ctxt_switches:", 0) == 0) t.voluntary = value();
    if (line.rfind("nonvoluntary_ctxt_switches:", 0) == 0) t.involuntary = value();
  }
}

double pct(std::int64_t part_ns, std::int64_t wall_ns) {
  return wall_ns > 0 ? 100.0 * static_cast<double>(part_ns) / static_cast<double>(wall_ns) : 0.0;
}

nlohmann::json thread_row(const ThreadSample& a, const ThreadSample& b, std::int64_t wall_ns, int loop_tid) {
  const std::int64_t run = b.run_ns - a.run_ns, wait = b.wait_ns - a.wait_ns;
  const std::int64_t user = b.user_ticks - a.user_ticks, kernel = b.kernel_ticks - a.kernel_ticks;
  const double on_cpu = pct(run, wall_ns);
  nlohmann::json split_user = nullptr, split_kernel = nullptr;  // under one tick: the split is unknown
  if (user + kernel > 0) {
    const double user_share = static_cast<double>(user) / static_cast<double>(user + kernel);
    split_user = on_cpu * user_share;
    split_kernel = on_cpu * (1.0 - user_share);
  }
  return {{"tid", b.tid},
          {"name", b.name},
          {"loop", b.tid == loop_tid},
          {"on_cpu_pct", on_cpu},
          {"user_pct", split_user},
          {"kernel_pct", split_kernel},
          {"runnable_pct", pct(wait, wall_ns)},
          {"asleep_pct", std::max(0.0, 100.0 - on_cpu - pct(wait, wall_ns))},
          {"voluntary", b.voluntary - a.voluntary},
          {"involuntary", b.involuntary - a.involuntary}};
}

}  // namespace

int current_tid() { return static_cast<int>(::syscall(SYS_gettid)); }

std::optional<ThreadSample> sample_thread(int tid) {
  const std::string dir = "/proc/self/task/" + std::to_string(tid);
  ThreadSample t;
  t.tid = tid;
  try {
    if (!read_stat(dir, t) || !read_schedstat(dir, t)) return std::nullopt;
    read_switches(dir, t);
  } catch (const std::exception&) {  // a field that is no number: the thread's files went away mid-read
    return std::nullopt;
  }
  return t;
}

ThreadSnapshot snapshot_threads() {
  ThreadSnapshot s;
  s.at_ns = transport::monotonic_ns();
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (auto t = sample_thread(std::stoi(name))) s.threads.push_back(std::move(*t));
  }
  return s;
}

nlohmann::json thread_profile(const ThreadSnapshot& before, const ThreadSnapshot& after, int loop_tid) {
  const std::int64_t wall_ns = after.at_ns - before.at_ns;
  std::map<int, const ThreadSample*> start;
  for (const auto& t : before.threads) start[t.tid] = &t;
  std::vector<nlohmann::json> rows;
  const ThreadSample zero;
  for (const auto& t : after.threads) {
    const auto it = start.find(t.tid);
    rows.push_back(thread_row(it == start.end() ? zero : *it->second, t, wall_ns, loop_tid));
  }
  std::sort(rows.begin(), rows.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["on_cpu_pct"].get<double>() > b["on_cpu_pct"].get<double>();
  });
  return {{"wall_s", static_cast<double>(wall_ns) * 1e-9},
          {"threads_before", before.threads.size()},
          {"threads_after", after.threads.size()},
          {"threads", rows}};
}

}  // namespace doblab::runtime
