#include "core/runtime/controller_engine.hpp"

#include <cmath>
#include <cstdlib>

namespace doblab::runtime {

using nlohmann::json;

ControllerEngine::ControllerEngine(const Scenario& s, EventSink& events, std::uint32_t axis)
    : s_(s),
      events_(events),
      cc_(ControllerConfig::from(s)),
      ts_ns_(std::llround(s.sample_time * 1e9)),
      horizon_(s.samples()),
      axis_(axis) {}

void ControllerEngine::reject(Rejection r, std::int64_t k) {
  rejected_.add(r);
  if (rejected_.total() <= 20) {
    events_.event("rejected", k, json{{"reason", to_string(r)}, {"topic", "doblab/state"}}.dump());
  }
}

// period error = (arrival interval)/(k steps) − T_s; jitter statistics in realtime only.
void ControllerEngine::account_period(ControllerRecord& rec, std::int64_t k, std::int64_t arrival_ns) {
  if (last_arrival_ > 0 && last_k_ >= 0) {
    rec.period_error_ns = (arrival_ns - last_arrival_) / std::max<std::int64_t>(1, k - last_k_) - ts_ns_;
    if (s_.mode == TimingMode::realtime) {
      jitter_sum_sq_ += static_cast<double>(rec.period_error_ns) * static_cast<double>(rec.period_error_ns);
      jitter_max_ = std::max<std::int64_t>(jitter_max_, std::llabs(rec.period_error_ns));
      ++jitter_n_;
    }
  }
  last_arrival_ = arrival_ns;
}

json ControllerEngine::end_record() const {
  json reasons = json::object();
  for (std::size_t i = 1; i < rejected_.by_reason.size(); ++i) {
    reasons[to_string(static_cast<Rejection>(i))] = rejected_.by_reason[i];
  }
  return json{{"steps", steps_},
              {"states_received", received_},
              {"missed_samples", missed_},
              {"duplicates", resends_},
              {"overruns", overruns_},
              {"states_lost_by_model", lost_by_model_},
              {"rejected_states", rejected_.total()},
              {"rejected_by_reason", reasons},
              {"period_jitter_rms_ns", jitter_n_ ? std::sqrt(jitter_sum_sq_ / static_cast<double>(jitter_n_)) : 0.0},
              {"period_jitter_max_ns", jitter_max_}};
}

}  // namespace doblab::runtime
