// Run directory files (DESIGN.md §6): trajectory.csv and summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/metrics.hpp"
#include "core/simulator.hpp"

namespace doblab {

std::vector<TrajectoryRow> trajectory_rows(const SimulationResult& r);
// Columns: k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,current_applied,qdd_des,q_meas,v_meas
// written with 17 significant digits so that runs can be compared bit for bit.
void write_trajectory_csv(const std::string& path, const std::vector<TrajectoryRow>& rows);
std::vector<TrajectoryRow> read_trajectory_csv(const std::string& path);
nlohmann::json summary_json(const Summary& s);
nlohmann::json scenario_json(const Scenario& s);  // the resolved parameters that a result used
void write_json(const std::string& path, const nlohmann::json& j);
std::string human_summary(const Scenario& s, const Summary& sum);

}  // namespace doblab
