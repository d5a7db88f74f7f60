// Where the monitor's joined rows and events go: the run directory's files (RunRecord) and, with
// --http, the live dashboard's lock-free feed (the same rows). The page is bound before the
// participant exists, so that the participant's name can carry its URL ("doblab-monitor
// http://127.0.0.1:PORT/"): the other sessions' pages find it in discovery and link to it.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/analysis/workspace.hpp"
#include "core/runtime/monitor_engine.hpp"
#include "core/runtime/run_record.hpp"
#include "core/scenario/session.hpp"
#include "dashboard/foxglove_server.hpp"
#include "dashboard/live_dashboard.hpp"
#include "nodes/node_options.hpp"

namespace doblab::monitor {

// A joint's row as the Foxglove feed carries it.
inline dashboard::FoxgloveSample foxglove_sample(std::size_t axis, const TrajectoryRow& r) {
  return {axis, r.k, r.t, r.q_ref, r.q, r.qdot, r.current, r.tau_dis, r.tau_dis_hat, r.current_applied, r.qdd_des,
          r.q_meas, r.v_meas};
}

// An events.jsonl line to the Foxglove feed, at its sample's time.
inline void foxglove_event(dashboard::FoxgloveServer* fox, const nlohmann::json& e, double sample_time) {
  if (fox) fox->push_event(e.dump(), static_cast<double>(e.value("k", std::int64_t{0})) * sample_time);
}

// An events.jsonl line to the live page.
inline void dashboard_event(dashboard::LiveDashboard& dash, const nlohmann::json& e) {
  dash.feed().push_event({e["k"].get<std::int64_t>(), e["source"].get<std::string>(), e["kind"].get<std::string>(),
                          e["detail"].dump()});
}

class Fanout : public runtime::RowSink {
 public:
  Fanout(runtime::RunRecord& r, double sample_time) : record_(r), sample_time_(sample_time) {}
  void row(const runtime::JoinedSample& s) override {
    record_.row(s);
    if (dash_) dash_->feed().push(s);
    if (fox_) fox_->push(foxglove_sample(0, s.row));
  }
  void event(const nlohmann::json& e) override {
    record_.event(e);
    foxglove_event(fox_, e, sample_time_);
    if (dash_) dashboard_event(*dash_, e);
  }
  dashboard::LiveDashboard* dash_ = nullptr;
  dashboard::FoxgloveServer* fox_ = nullptr;

 private:
  runtime::RunRecord& record_;
  double sample_time_;
};

// The joint a robot's live page shows (--axes I, default 0); 0 for one axis.
inline std::size_t page_axis(const transport::NodeOptions& o) { return o.axes.empty() ? 0 : o.axes.front(); }

// A robot's rows to its live page: the page's joint's. For a planar_2r arm each goes once both
// joints' rows of its k came (the robot's monitor releases a sample's rows in axis order), with
// both q, for the page's drawing of the arm.
class PageRows {
 public:
  PageRows(std::size_t page_axis, bool arm) : page_(page_axis), arm_(arm) {}
  void row(dashboard::LiveDashboard& dash, std::size_t axis, const runtime::JoinedSample& j) {
    if (!arm_) {
      if (axis == page_) dash.feed().push(j);
      return;
    }
    if (j.row.k != k_) {
      flush(dash);
      k_ = j.row.k;
      q_[0] = q_[1] = dashboard::kNaN;
    }
    if (axis < 2) q_[axis] = j.row.q;
    if (axis == page_) pending_ = j;
    if (axis == 1) flush(dash);
  }
  void flush(dashboard::LiveDashboard& dash) {
    if (pending_) dash.feed().push(*pending_, q_[0], q_[1]);
    pending_.reset();
  }

 private:
  std::size_t page_;
  bool arm_;
  std::int64_t k_ = -1;
  double q_[2] = {dashboard::kNaN, dashboard::kNaN};
  std::optional<runtime::JoinedSample> pending_;
};

// --http: the page, or null with `error` set (the node exits 2 with it); null without --http.
// A robot's page shows one joint, predicted as its decoupled loop at M_ii of the initial
// configuration (as `doblab dashboard --axis I` and the report do).
inline std::unique_ptr<dashboard::LiveDashboard> open_dashboard(const transport::NodeOptions& o, const Scenario& s,
                                                                const std::string& dir, std::uint64_t run_id,
                                                                std::string& error) {
  if (!o.http) return nullptr;
  try {
    nlohmann::json meta{{"dir", dir}, {"run_id", runtime::run_id_text(run_id)}};
    if (!s.robot) return std::make_unique<dashboard::LiveDashboard>(*o.http, s, meta);
    const std::size_t i = page_axis(o);
    meta["joint"] = i;  // as the replay of one joint names it (dashboard/replay.cpp)
    meta["axes"] = s.axes.size();
    meta["name"] = s.name + " joint " + std::to_string(i);
    if (s.robot->model == RobotModel::planar_2r) {  // the page draws the arm from arm_q1, arm_q2
      meta["arm_links"] = {s.robot->arm.links[0].length, s.robot->arm.links[1].length};
    }
    const Scenario joint = analysis::decoupled_joint(s, i, analysis::joint_range(s, i).inertia_initial);
    return std::make_unique<dashboard::LiveDashboard>(*o.http, joint, meta);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
}

}  // namespace doblab::monitor
