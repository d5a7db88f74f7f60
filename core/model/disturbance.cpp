#include "core/model/disturbance.hpp"

#include <cmath>
#include <numbers>

namespace doblab {

double step_load(const DisturbanceParams& d, double t) {
  double sum = 0.0;
  for (const auto& s : d.load_steps) {
    if (t >= s.time) sum += s.torque;
  }
  return sum;
}

double sine_load(const DisturbanceParams& d, double t) {
  if (d.sine.amplitude == 0.0) return 0.0;
  return d.sine.amplitude * std::sin(2.0 * std::numbers::pi * d.sine.frequency * t);
}

double multisine_sample(const MultisineLoad& m, std::int64_t j) {
  if (!m.active() || m.period_samples <= 0) return 0.0;
  const auto j_start = static_cast<std::int64_t>(std::ceil(m.start / m.sample_time - 1e-9));
  if (j < j_start) return 0.0;
  const std::int64_t n = m.period_samples;
  const double phase = static_cast<double>(((j % n) + n) % n) / static_cast<double>(n);  // exact in one period
  double sum = 0.0;
  for (std::size_t i = 0; i < m.harmonics.size(); ++i) {
    sum += std::cos(2.0 * std::numbers::pi * std::fmod(m.harmonics[i] * phase, 1.0) + m.phases[i]);
  }
  return m.amplitude * sum;
}

double multisine_load(const MultisineLoad& m, double t) {
  if (!m.active() || !(m.sample_time > 0.0)) return 0.0;
  return multisine_sample(m, static_cast<std::int64_t>(std::floor(t / m.sample_time + 1e-9)));
}

std::vector<int> log_spaced_harmonics(int count, std::int64_t nyquist) {
  std::vector<int> out;
  if (count <= 0 || nyquist < 1) return out;
  const auto n = static_cast<int>(std::min<std::int64_t>(count, nyquist));
  if (n == 1) return {1};
  // Greedy: the i-th tone is the log-spaced target or the next free integer; the tail is pulled
  // back so that the last one is exactly nyquist.
  for (int i = 0; i < n; ++i) {
    const double target = std::exp(std::log(static_cast<double>(nyquist)) * i / (n - 1));
    int m = static_cast<int>(std::llround(target));
    if (!out.empty() && m <= out.back()) m = out.back() + 1;
    out.push_back(m);
  }
  // Increasing from the front may overshoot nyquist: fix from the back.
  out.back() = static_cast<int>(nyquist);
  for (int i = n - 2; i >= 0; --i) {
    if (out[static_cast<std::size_t>(i)] >= out[static_cast<std::size_t>(i) + 1]) {
      out[static_cast<std::size_t>(i)] = out[static_cast<std::size_t>(i) + 1] - 1;
    }
  }
  return out;
}

std::vector<double> multisine_phases(const std::vector<int>& harmonics, std::int64_t period_samples, bool schroeder) {
  std::vector<double> phases(harmonics.size(), 0.0);
  const double k = static_cast<double>(harmonics.size());
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const double n = static_cast<double>(i + 1);
    const bool nyquist = 2 * static_cast<std::int64_t>(harmonics[i]) == period_samples;
    if (schroeder && !nyquist) phases[i] = std::remainder(-std::numbers::pi * n * (n - 1.0) / k, 2.0 * std::numbers::pi);
  }
  return phases;
}

double friction_torque(const Friction& f, double qdot) {
  double tau = f.viscous * qdot;
  if (f.coulomb != 0.0) tau += f.coulomb * std::tanh(qdot / f.coulomb_velocity);
  return tau;
}

double disturbance_torque(const DisturbanceParams& d, double t, double qdot) {
  return step_load(d, t) + sine_load(d, t) + multisine_load(d.multisine, t) + friction_torque(d.friction, qdot);
}

}  // namespace doblab
