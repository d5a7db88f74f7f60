// Run directory files (DESIGN.md §6): trajectory.csv and summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/metrics.hpp"
#include "core/simulator.hpp"

namespace doblab {

std::vector<TrajectoryRow> trajectory_rows(const SimulationResult& r);
// Columns: k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,current_applied,qdd_des,q_meas,v_meas
// written with 17 significant digits so that runs can be compared bit for bit.
// Every write is checked and the file appears only complete (core/atomic_file.hpp): a failure
// throws OutputError naming the path and strerror, and leaves no partial file behind.
void write_trajectory_csv(const std::string& path, const std::vector<TrajectoryRow>& rows);

// The same file written row by row as a run goes (O(1) memory); commit() publishes it.
class TrajectoryCsvWriter {
 public:
  explicit TrajectoryCsvWriter(const std::string& path);  // writes the header
  void append(const TrajectoryRow& r);
  void commit();
  std::int64_t rows() const { return rows_; }

 private:
  AtomicFile file_;
  std::int64_t rows_ = 0;
};

std::vector<TrajectoryRow> read_trajectory_csv(const std::string& path);
nlohmann::json summary_json(const Summary& s);
nlohmann::json scenario_json(const Scenario& s);  // the resolved parameters that a result used
// Checked and atomic like the CSV; invalid UTF-8 in strings is replaced (U+FFFD), never a throw.
void write_json(const std::string& path, const nlohmann::json& j);
std::string human_summary(const Scenario& s, const Summary& sum);

}  // namespace doblab
