#include <gtest/gtest.h>

#include "core/loop/controller.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(Controller, CommandIsNominalInverseDynamicsPlusEstimate) {
  Scenario s = test::paper_scenario("fig6_regulation.yaml", {"controller.alpha=0.5", "controller.nominal_torque_constant=0.2"});
  const ControllerConfig c = ControllerConfig::from(s);
  ControllerState st;
  const double ts = s.sample_time, jn = s.controller.nominal_inertia, kn = 0.2, g = 1000.0;
  double tau = 0, v_prev = 0, e_prev = 0;
  const double qs[] = {0.0, 0.001, 0.004, 0.01}, vs[] = {0.0, 2.0, 4.0, 5.5};
  for (int k = 0; k < 4; ++k) {
    const ControllerOutput o = controller_step(c, st, k, qs[k], vs[k]);
    const double e = 1.0 - qs[k];
    const double qdd = 1000.0 * e + 25.0 * (e - e_prev) / ts;
    tau += g * jn * (ts * qdd - (vs[k] - v_prev));
    EXPECT_EQ(o.q_ref, 1.0);
    EXPECT_NEAR(o.qdd_des, qdd, 1e-9);
    EXPECT_NEAR(o.tau_hat, tau, 1e-12);
    EXPECT_NEAR(o.current, (jn * qdd + tau) / kn, 1e-9);
    e_prev = e;
    v_prev = vs[k];
  }
}

TEST(Controller, SaturationAndDigitalVelocityFilter) {
  Scenario s = test::paper_scenario("fig6_regulation.yaml",
                                    {"plant.current_limit=2.0", "plant.sensor.velocity_bandwidth=500",
                                     "plant.sensor.velocity_filter=digital", "controller.dob.variant=time_aligned"});
  const ControllerConfig c = ControllerConfig::from(s);
  EXPECT_NEAR(c.digital_gv_ts, 500 * 1e-4, 1e-15);
  ControllerState st;
  const ControllerOutput o = controller_step(c, st, 0, 0.0, 1.0);
  EXPECT_EQ(o.current, 2.0);  // the kick saturates
  EXPECT_EQ(st.dob.current_prev, 2.0);  // the DOb remembers the saturated command
  EXPECT_NEAR(st.velocity.v_filtered, 0.05 / 1.05, 1e-15);  // v_f = (0 + g_vT·v)/(1 + g_vT)
  EXPECT_EQ(st.dob.v_prev, st.velocity.v_filtered);  // the DOb sees the filtered velocity
}
