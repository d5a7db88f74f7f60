#include "core/plant_loop.hpp"

#include <cmath>

namespace doblab {

PlantLoop::PlantLoop(const Scenario& s)
    : ts_(s.sample_time),
      n_(s.samples()),
      bound_(s.divergence_bound),
      plant_(s.plant, s.sample_time),
      sensor_(s.plant.sensor),
      state_link_(s.network.state_delay, s.network.loss.state, s.network.loss, kStateStream),
      command_link_(s.network.command_delay, s.network.loss.command, s.network.loss, kCommandStream),
      state_(plant_.initial_state()) {
  pieces_.reserve(4);
}

Measurement PlantLoop::sample() {
  const Measurement m = sensor_.sample(state_);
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
  const LinkDecision s = state_link_.next();
  const LinkDecision c = command_link_.next();
  SampleFate f{!s.lost, !s.lost && !c.lost, s.delay_samples + c.delay_samples};
  if (f.command_delivered) {
    expected_[k_] = f.loop_delay_samples;
  } else if (f.state_delivered) {
    lost_by_model_.insert(k_);
  }
  return f;
}

CommandOutcome PlantLoop::command(std::int64_t k, double current) {
  auto it = expected_.find(k);
  if (it == expected_.end()) {
    if (lost_by_model_.erase(k)) return CommandOutcome::lost_by_model;
    return CommandOutcome::unexpected;
  }
  timeline_.add_delayed(k, it->second, current);
  expected_.erase(it);
  return CommandOutcome::applied;
}

void PlantLoop::abandon_awaited() {
  if (!expected_.empty()) expected_.erase(expected_.begin());
}

void PlantLoop::command_now(std::int64_t k, double current, double fraction) {
  timeline_.add_at(k, k_, fraction, current);
}

std::optional<std::int64_t> PlantLoop::awaited_command() const {
  if (expected_.empty()) return std::nullopt;
  const auto& [k, delay] = *expected_.begin();
  // Due in the interval [t_k', t_k'+1) with k' = k + ⌊δ⌋.
  if (k + static_cast<std::int64_t>(std::floor(delay)) <= k_) return k;
  return std::nullopt;
}

void PlantLoop::advance() {
  timeline_.pieces(k_, pieces_);
  const double t0 = t();
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const double start = pieces_[i].offset;
    const double end = i + 1 < pieces_.size() ? pieces_[i + 1].offset : 1.0;
    state_ = plant_.advance(state_, t0 + start * ts_, (end - start) * ts_, pieces_[i].current);
  }
  ++k_;
}

void PlantLoop::safe_state() {
  expected_.clear();
  timeline_.hold_zero();
}

}  // namespace doblab
