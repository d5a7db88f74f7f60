// Removing exactly the Fast DDS shared-memory files of this launcher's own nodes, instead of `fastdds shm clean`, which removes every unused segment on the machine.
// Fast DDS 2.9's SHM transport keeps, in /dev/shm:
//   a segment   fastrtps_<16 [0-9a-z]>  with its lock  fastrtps_<id>_el, flock(2)-held by the
//               process that created the segment for as long as it lives (readers open the
//               lock file too, but never hold it);
//   a port      fastrtps_port<N>  with listener locks  fastrtps_port<N>_el | _sl  (flock-held by
//               its listeners) and the semaphore  sem.fastrtps_port<N>_mutex.
// The segment id is random, so a file's owner is only known while it lives: observe() records,
// from /proc/locks, the lock files each node holds (by inode); clean() removes a dead node's
// recorded files when their lock file is still the same file (inode and ctime) and nobody holds it any more
// (checked by taking the lock ourselves, as `fastdds shm clean` does).
#pragma once

#include <sys/types.h>

#include <map>
#include <tuple>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace doblab::cli {

// A Fast DDS lock file name -> the files it guards (the lock included); empty when `name` is
// not one (e.g. a segment or a foreign file).
std::vector<std::string> shm_files_of_lock(const std::string& name);

// /proc/locks text -> the inodes (device major, minor, inode) on which `pid` holds a flock.
struct LockedInode {
  unsigned major = 0, minor = 0;
  unsigned long long inode = 0;
  bool operator<(const LockedInode& o) const {
    return std::tie(major, minor, inode) < std::tie(o.major, o.minor, o.inode);
  }
};
std::map<pid_t, std::set<LockedInode>> parse_proc_locks(const std::string& text);

class ShmOwnership {
 public:
  explicit ShmOwnership(std::string dir = "/dev/shm", std::string locks = "/proc/locks");
  // Records the Fast DDS lock files in the directory that each of `pids` holds now.
  void observe(const std::vector<pid_t>& pids);
  std::vector<std::string> owned(pid_t pid) const;  // lock file names recorded for pid
  // Removes the files of every lock recorded for `pid` (a node that has ended) that is still
  // the same file and unheld; returns the names removed.
  std::vector<std::string> clean(pid_t pid);

 private:
  std::string dir_, locks_;
  struct Identity {  // a file, as opposed to a later one under the same name (inodes are reused)
    unsigned long long inode = 0;
    long long ctime_ns = 0;
    bool operator==(const Identity&) const = default;
  };
  std::map<pid_t, std::map<std::string, Identity>> owned_;  // pid -> lock name -> file
};

}  // namespace doblab::cli
