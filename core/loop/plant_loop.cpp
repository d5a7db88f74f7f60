#include "core/loop/plant_loop.hpp"

#include <algorithm>
#include <cmath>

namespace doblab {

namespace {
// A load pulse is two load steps, +τ at t_from and −τ at t_to, at the exact sample instants
// (k·T_s, the same product as PlantLoop::t()), so the plant integrates up to them and restarts.
PlantParams with_load_pulses(PlantParams p, const FaultTimeline& t, double ts) {
  for (const Fault& f : t.faults) {
    if (f.kind != FaultKind::load_pulse) continue;
    p.disturbance.load_steps.push_back({static_cast<double>(f.k_from) * ts, f.torque});
    p.disturbance.load_steps.push_back({static_cast<double>(f.k_to) * ts, -f.torque});
  }
  return p;
}
}  // namespace

PlantLoop::PlantLoop(const Scenario& s)
    : standby_(s.controller.standby),
      controller_down_(s.faults.controller_down(s.samples())),
      ts_(s.sample_time),
      n_(s.samples()),
      bound_(s.divergence_bound),
      plant_(with_load_pulses(s.plant, s.faults, s.sample_time), s.sample_time),
      sensor_(s.plant.sensor),
      position_delay_(s.plant.sensor.position_delay, s.plant.initial_position),
      partial_q_(s.plant.initial_position),
      sensor_faults_(s.faults, s.plant.sensor.seed),
      state_line_(s, FaultPath::state),
      command_line_(s, FaultPath::command),
      state_(plant_.initial_state()) {
  pieces_.reserve(4);
  for (const Fault& f : s.faults.faults) {
    if (f.kind == FaultKind::inertia_change || f.kind == FaultKind::torque_constant_change ||
        f.kind == FaultKind::current_limit_change) {
      changes_.push_back(f);
    }
  }
  std::stable_sort(changes_.begin(), changes_.end(), [](const Fault& a, const Fault& b) { return a.k_from < b.k_from; });
}

// J_m, K_τ or the current limit from sample k on: a new discretisation of the same plant state.
void PlantLoop::apply_parameter_changes() {
  if (change_cursor_ >= changes_.size() || changes_[change_cursor_].k_from > k_) return;
  PlantParams p = plant_.params();
  for (; change_cursor_ < changes_.size() && changes_[change_cursor_].k_from <= k_; ++change_cursor_) {
    const Fault& f = changes_[change_cursor_];
    if (f.kind == FaultKind::inertia_change) p.inertia = *f.value;
    if (f.kind == FaultKind::torque_constant_change) p.torque_constant = *f.value;
    if (f.kind == FaultKind::current_limit_change) p.current_limit = f.value;
  }
  plant_ = ServoPlant(p, ts_);
}

bool PlantLoop::controller_answers(std::int64_t k) {
  if (standby_) return true;  // the standby answers while the primary is down (§8)
  while (down_cursor_ < controller_down_.size() && controller_down_[down_cursor_].second <= k) ++down_cursor_;
  return !(down_cursor_ < controller_down_.size() && controller_down_[down_cursor_].first <= k);
}

Measurement PlantLoop::sample() {
  apply_parameter_changes();
  PlantState seen = state_;
  if (position_delay_.active()) {
    seen.q = position_delay_.sample(position_delay_.params().fraction > 0.0 ? partial_q_ : state_.q);
  }
  const Measurement m = sensor_faults_.apply(k_, sensor_.sample(seen));
  record_.k = k_;
  record_.t = t();
  record_.q = state_.q;
  record_.qdot = state_.qdot;
  record_.q_meas = m.q;
  record_.v_meas = m.v;
  record_.current_applied = plant_.saturate(timeline_.held());
  record_.tau_dis = plant_.disturbance_at(record_.t, state_);
  if (!std::isfinite(state_.q) || !std::isfinite(state_.qdot) || std::abs(state_.q) > bound_) diverged_ = true;
  return m;
}

SampleFate PlantLoop::fate() {
  const LinkDecision s = state_line_.fate(k_);
  const LinkDecision c = command_line_.fate(k_);
  const bool answered = controller_answers(k_);
  SampleFate f{!s.lost, answered, !s.lost && answered && !c.lost, s.delay_samples + c.delay_samples};
  // A delivered state is answered within its sample even when the model loses the answer: the
  // controller then has stepped state k before state k+1 goes out, as in `simulate`.
  if (f.state_delivered && f.answered) expected_[k_] = {f.loop_delay_samples, !f.command_delivered};
  return f;
}

CommandOutcome PlantLoop::command(std::int64_t k, double current) {
  auto it = expected_.find(k);
  if (it == expected_.end()) return CommandOutcome::unexpected;
  const Expected e = it->second;
  expected_.erase(it);
  if (e.lost) return CommandOutcome::lost_by_model;
  timeline_.add_delayed(k, e.delay_samples, current);
  return CommandOutcome::applied;
}

void PlantLoop::abandon_awaited() {
  if (const auto k = awaited_command()) expected_.erase(*k);
}

void PlantLoop::command_now(std::int64_t k, double current, double fraction) {
  timeline_.add_at(k, k_, fraction, current);
}

std::optional<std::int64_t> PlantLoop::awaited_command() const {
  // Lockstep receives the answer to state k within sample k, whatever its delay: the delay
  // decides when it takes effect (CommandTimeline), never when it is taken in. So what the plant
  // does at k depends on k alone, not on how early a delayed command happened to arrive.
  if (expected_.empty() || expected_.begin()->first > k_) return std::nullopt;
  return expected_.begin()->first;
}

const std::vector<ZohPiece>& PlantLoop::take_pieces() {
  timeline_.pieces(k_, pieces_);
  return pieces_;
}

void PlantLoop::advance_to(const PlantState& next) {
  state_ = next;
  ++k_;
}

void PlantLoop::advance() {
  take_pieces();
  const double t0 = t();
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const double start = pieces_[i].offset;
    const double end = i + 1 < pieces_.size() ? pieces_[i + 1].offset : 1.0;
    if (position_delay_.params().fraction > 0.0) {
      // q(t_k+1 − f·T_s): the same piece integrated again up to that instant (position_delay.hpp).
      const double at = position_delay_.partial_offset();
      if (at == start) partial_q_ = state_.q;
      if (at > start && at < end) partial_q_ = plant_.advance(state_, t0 + start * ts_, (at - start) * ts_, pieces_[i].current).q;
    }
    state_ = plant_.advance(state_, t0 + start * ts_, (end - start) * ts_, pieces_[i].current);
  }
  ++k_;
}

void PlantLoop::safe_state() {
  expected_.clear();
  timeline_.hold_zero();
}

}  // namespace doblab
