// The Foxglove feed's messages in the MCAP export's form (one vocabulary: core/rundir/mcap_export.hpp).
#include "core/rundir/mcap_export.hpp"
#include "core/rundir/metrics.hpp"
#include "dashboard/foxglove_server.hpp"

namespace doblab::dashboard {

void foxglove_messages(const FoxgloveSample& s, std::string& plant, std::string& controller) {
  TrajectoryRow r;
  r.k = s.k;
  r.t = s.t;
  r.q_ref = s.q_ref;
  r.q = s.q;
  r.qdot = s.qdot;
  r.current = s.current;
  r.tau_dis = s.tau_dis;
  r.tau_dis_hat = s.tau_dis_hat;
  r.current_applied = s.current_applied;
  r.qdd_des = s.qdd_des;
  r.q_meas = s.q_meas;
  r.v_meas = s.v_meas;
  plant_message(plant, r);
  controller_message(controller, r);
}

}  // namespace doblab::dashboard
