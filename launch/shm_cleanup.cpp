#include "launch/shm_cleanup.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cctype>
#include <fstream>
#include <sstream>

namespace doblab::cli {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool all_of(const std::string& s, std::size_t from, std::size_t to, int (*pred)(int)) {
  if (from >= to) return false;
  for (std::size_t i = from; i < to; ++i) {
    if (!pred(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

int is_id_char(int c) { return std::isdigit(c) || (c >= 'a' && c <= 'z'); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

long long ctime_ns(const struct stat& st) {
  return static_cast<long long>(st.st_ctim.tv_sec) * 1'000'000'000LL + st.st_ctim.tv_nsec;
}

}  // namespace

std::vector<std::string> shm_files_of_lock(const std::string& name) {
  const std::string prefix = "fastrtps_";
  if (name.compare(0, prefix.size(), prefix) != 0 || name.size() < prefix.size() + 4) return {};
  const bool el = ends_with(name, "_el"), sl = ends_with(name, "_sl");
  if (!el && !sl) return {};
  const std::string base = name.substr(0, name.size() - 3);
  const std::string port = "fastrtps_port";
  if (base.compare(0, port.size(), port) == 0) {
    if (base.size() > port.size() + 5 || !all_of(base, port.size(), base.size(), [](int c) { return std::isdigit(c); })) {
      return {};
    }
    // a port: the segment, both listener locks, the mutex semaphore
    return {base, base + "_el", base + "_sl", "sem." + base + "_mutex"};
  }
  if (!el || base.size() != prefix.size() + 16 || !all_of(base, prefix.size(), base.size(), is_id_char)) return {};
  return {base, name};  // a segment and its lock
}

std::map<pid_t, std::set<LockedInode>> parse_proc_locks(const std::string& text) {
  // "1: FLOCK  ADVISORY  WRITE 5119 00:1b:15058 0 EOF"; blocked waiters have "->" after the id
  std::map<pid_t, std::set<LockedInode>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string id, type, mode, rw, dev;
    long pid = 0;
    if (!(f >> id >> type) || type == "->") continue;
    if (type != "FLOCK" || !(f >> mode >> rw >> pid >> dev)) continue;
    LockedInode li;
    unsigned long long ino = 0;
    if (std::sscanf(dev.c_str(), "%x:%x:%llu", &li.major, &li.minor, &ino) != 3) continue;
    li.inode = ino;
    out[static_cast<pid_t>(pid)].insert(li);
  }
  return out;
}

ShmOwnership::ShmOwnership(std::string dir, std::string locks) : dir_(std::move(dir)), locks_(std::move(locks)) {}

void ShmOwnership::observe(const std::vector<pid_t>& pids) {
  const auto held = parse_proc_locks(read_text(locks_));
  bool any = false;
  for (pid_t p : pids) any = any || held.count(p);
  if (!any) return;
  DIR* d = ::opendir(dir_.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (shm_files_of_lock(name).empty()) continue;
    struct stat st {};
    if (::stat((dir_ + "/" + name).c_str(), &st) != 0) continue;
    const LockedInode li{major(st.st_dev), minor(st.st_dev), static_cast<unsigned long long>(st.st_ino)};
    for (pid_t p : pids) {
      auto it = held.find(p);
      if (it != held.end() && it->second.count(li)) owned_[p][name] = {li.inode, ctime_ns(st)};
    }
  }
  ::closedir(d);
}

std::vector<std::string> ShmOwnership::owned(pid_t pid) const {
  std::vector<std::string> v;
  auto it = owned_.find(pid);
  if (it == owned_.end()) return v;
  for (const auto& [name, id] : it->second) v.push_back(name);
  return v;
}

std::vector<std::string> ShmOwnership::clean(pid_t pid) {
  std::vector<std::string> removed;
  auto it = owned_.find(pid);
  if (it == owned_.end()) return removed;
  for (const auto& [lock, id] : it->second) {
    const std::string path = dir_ + "/" + lock;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;  // gone already (the node removed it, or someone cleaned it)
    struct stat st {};
    // Still the file the node held, and nobody holds it now: we hold it while removing.
    const bool ours =
        ::fstat(fd, &st) == 0 && Identity{static_cast<unsigned long long>(st.st_ino), ctime_ns(st)} == id;
    if (ours && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      for (const std::string& f : shm_files_of_lock(lock)) {
        if (::unlink((dir_ + "/" + f).c_str()) == 0) removed.push_back(f);
      }
    }
    ::close(fd);
  }
  owned_.erase(it);
  return removed;
}

}  // namespace doblab::cli
