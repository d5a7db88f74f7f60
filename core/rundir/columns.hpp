// The columns of the run directory's CSV files (docs/record.md): their names, units and
// meanings in one place. The writers' headers and the column sidecars (trajectory.columns.json,
// timing.columns.json) are made from these tables, and every reader names a column through
// doblab::column, so no other file spells a column.
#pragma once

#include <array>
#include <string>

namespace doblab {

namespace column {
// trajectory.csv
inline constexpr const char* k = "k";
inline constexpr const char* t = "t";
inline constexpr const char* axis = "axis";  // after t, only in a run of several axes
inline constexpr const char* q_ref = "q_ref";
inline constexpr const char* q = "q";
inline constexpr const char* qdot = "qdot";
inline constexpr const char* current = "current";
inline constexpr const char* tau_dis = "tau_dis";
inline constexpr const char* tau_dis_hat = "tau_dis_hat";
inline constexpr const char* current_applied = "current_applied";
inline constexpr const char* qdd_des = "qdd_des";
inline constexpr const char* q_meas = "q_meas";
inline constexpr const char* v_meas = "v_meas";
// timing.csv (k and t as above)
inline constexpr const char* command_latency_us = "command_latency_us";
inline constexpr const char* plant_period_error_us = "plant_period_error_us";
inline constexpr const char* controller_period_error_us = "controller_period_error_us";
inline constexpr const char* compute_us = "compute_us";
inline constexpr const char* deadline_miss = "deadline_miss";
inline constexpr const char* watchdog = "watchdog";
inline constexpr const char* late = "late";
inline constexpr const char* controller_sample = "controller_sample";
}  // namespace column

struct ColumnDoc {
  const char* name;
  const char* unit;
  const char* description;
};

// In file order.
extern const std::array<ColumnDoc, 12> kTrajectoryColumns;
extern const std::array<ColumnDoc, 10> kTimingColumns;
extern const ColumnDoc kAxisColumn;  // trajectory.csv of several axes: after t (rows by k, then axis)

// "name,name,…" without the newline.
template <std::size_t N>
std::string csv_header(const std::array<ColumnDoc, N>& columns) {
  std::string h;
  for (const auto& c : columns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

}  // namespace doblab
