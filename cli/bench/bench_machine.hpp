// The machine a `doblab bench` ran on, for reading its figures: CPU model (/proc/cpuinfo), cores
// (std::thread::hardware_concurrency), kernel (uname), the load average (/proc/loadavg) at the
// start (and, set by the bench, at the end) and the effective uid (scheduling rights). The
// scheduling the plant obtained (policy, priority, memory lock, timer slack) is not a machine
// fact: it is in the plant's own end record (plant.scheduling), which the table prints.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace doblab::bench {

// {cpu_model, cores, kernel, kernel_version, load_average_start, euid}.
nlohmann::json machine_facts();
// The 1, 5 and 15 min load averages, [a, b, c].
nlohmann::json load_average();
// Now in UTC, "2026-12-16T21:10:00Z".
std::string utc_now_iso();

}  // namespace doblab::bench
