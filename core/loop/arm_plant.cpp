#include "core/loop/arm_plant.hpp"

#include <algorithm>
#include <cmath>

namespace doblab {

ArmPlant::ArmPlant(const Scenario& s)
    : arm_(s.robot->arm),
      joints_{ServoPlant(s.axes[0].plant, s.sample_time), ServoPlant(s.axes[1].plant, s.sample_time)},
      substeps_(s.robot->substeps),
      ts_(s.sample_time) {
  for (const Fault& f : s.faults.faults) {
    if (f.kind == FaultKind::payload_change) payloads_.emplace_back(f.k_from, *f.value);
  }
  std::stable_sort(payloads_.begin(), payloads_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
}

ArmState ArmPlant::integrate_part(const ArmState& x, double t0, double a, double b,
                                  const std::array<double, 2>& current) const {
  const double mid = t0 + 0.5 * (a + b) * ts_;
  std::array<double, 2> drive{};
  for (std::size_t i = 0; i < 2; ++i) {
    const DisturbanceParams& d = joints_[i].params().disturbance;
    drive[i] = joints_[i].params().torque_constant * joints_[i].saturate(current[i]) - step_load(d, mid) -
               multisine_load(d.multisine, mid);
  }
  auto torque = [&](double t, const Eigen::Vector2d& qdot) {
    Eigen::Vector2d tau;
    for (int i = 0; i < 2; ++i) {
      const DisturbanceParams& d = joints_[static_cast<std::size_t>(i)].params().disturbance;
      const double sine = d.sine.amplitude != 0.0 ? sine_load(d, t) : 0.0;
      tau(i) = drive[static_cast<std::size_t>(i)] - sine - friction_torque(d.friction, qdot(i));
    }
    return tau;
  };
  const int steps = std::max(1, static_cast<int>(std::ceil(substeps_ * (b - a) - 1e-9)));
  return arm_.rk4(x, t0 + a * ts_, (b - a) * ts_, steps, torque);
}

std::array<PlantState, 2> ArmPlant::advance(std::int64_t k, const std::array<PlantState, 2>& x,
                                            const std::array<const std::vector<ZohPiece>*, 2>& pieces) {
  for (; payload_cursor_ < payloads_.size() && payloads_[payload_cursor_].first <= k; ++payload_cursor_) {
    arm_.set_payload(payloads_[payload_cursor_].second);
  }
  std::vector<double>& cuts = cuts_;  // reused: no allocation per sample
  cuts.assign({0.0, 1.0});
  for (const auto* p : pieces) {
    for (const ZohPiece& z : *p) cuts.push_back(z.offset);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  ArmState s;
  s.q = Eigen::Vector2d(x[0].q, x[1].q);
  s.qdot = Eigen::Vector2d(x[0].qdot, x[1].qdot);
  const double t0 = static_cast<double>(k) * ts_;
  std::array<std::size_t, 2> at{0, 0};  // each joint's piece in effect
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    std::array<double, 2> current{};
    for (std::size_t i = 0; i < 2; ++i) {
      const std::vector<ZohPiece>& p = *pieces[i];
      while (at[i] + 1 < p.size() && p[at[i] + 1].offset <= cuts[c]) ++at[i];
      current[i] = p[at[i]].current;
    }
    s = integrate_part(s, t0, cuts[c], cuts[c + 1], current);
  }
  return {PlantState{s.q(0), s.qdot(0), x[0].v_filter}, PlantState{s.q(1), s.qdot(1), x[1].v_filter}};
}

}  // namespace doblab
