// One writer per output directory: an exclusive flock on DIR/.doblab-run.lock, held until the
// process ends (the descriptor stays open on purpose; the kernel drops the lock with the
// process, so a killed writer leaves no stale lock). `doblab run` (the launcher: its nodes write
// under its lock), `doblab simulate` and a monitor started by hand take it.
#pragma once

#include <optional>
#include <string>

namespace doblab {

// nullopt once the lock is held; else why not ("another doblab run or simulate is writing into
// DIR (choose another --out)" or the errno text of the lock file).
std::optional<std::string> lock_run_dir(const std::string& dir);

}  // namespace doblab
