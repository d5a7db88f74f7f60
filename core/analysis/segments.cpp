#include "core/analysis/segments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/analysis/analyzer.hpp"

namespace doblab::analysis {

bool is_linear_fault(FaultKind k) {
  return k == FaultKind::delay || k == FaultKind::inertia_change || k == FaultKind::torque_constant_change;
}

bool has_linear_faults(const FaultTimeline& t) {
  return std::any_of(t.faults.begin(), t.faults.end(), [](const Fault& f) { return is_linear_fault(f.kind); });
}

std::vector<TimelineSegment> timeline_segments(const Scenario& s) {
  const std::int64_t n = s.samples();
  std::vector<std::int64_t> cuts{0, n};
  for (const Fault& f : s.faults.faults) {
    if (!is_linear_fault(f.kind)) continue;
    cuts.push_back(f.k_from);
    if (is_window(f.kind)) cuts.push_back(f.k_to);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  cuts.erase(std::remove_if(cuts.begin(), cuts.end(), [n](std::int64_t k) { return k < 0 || k > n; }), cuts.end());

  Scenario base = s;
  base.faults = FaultTimeline{};
  base.expect = Expectations{};
  // Instants in order of k, then file order (the later entry wins at one k).
  std::vector<const Fault*> instants;
  for (const Fault& f : s.faults.faults) {
    if (f.kind == FaultKind::inertia_change || f.kind == FaultKind::torque_constant_change) instants.push_back(&f);
  }
  std::stable_sort(instants.begin(), instants.end(), [](const Fault* a, const Fault* b) { return a->k_from < b->k_from; });

  std::vector<TimelineSegment> out;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    TimelineSegment seg;
    seg.k_from = cuts[i];
    seg.k_to = cuts[i + 1];
    seg.from = static_cast<double>(seg.k_from) * s.sample_time;
    seg.to = static_cast<double>(seg.k_to) * s.sample_time;
    seg.scenario = base;
    for (const Fault* f : instants) {
      if (f->k_from > seg.k_from) break;
      if (f->kind == FaultKind::inertia_change) seg.scenario.plant.inertia = *f->value;
      if (f->kind == FaultKind::torque_constant_change) seg.scenario.plant.torque_constant = *f->value;
    }
    for (const Fault& f : s.faults.faults) {
      if (f.kind != FaultKind::delay || !f.active_at(seg.k_from)) continue;
      if (f.on_path(FaultPath::state)) seg.scenario.network.state_delay = f.delay;
      if (f.on_path(FaultPath::command)) seg.scenario.network.command_delay = f.delay;
    }
    for (const Fault& f : s.faults.faults) {
      const bool in_effect = f.kind == FaultKind::delay ? f.active_at(seg.k_from)
                                                        : is_linear_fault(f.kind) && f.k_from <= seg.k_from;
      if (in_effect) seg.faults.push_back(f.index);
    }
    out.push_back(std::move(seg));
  }
  return out;
}

SegmentPrediction predict_segment(const TimelineSegment& seg, LoopMemo<double>& memo) {
  const Scenario& s = seg.scenario;
  SegmentPrediction p;
  p.k_from = seg.k_from;
  p.k_to = seg.k_to;
  p.from = seg.from;
  p.to = seg.to;
  p.inertia = s.plant.inertia;
  p.torque_constant = s.plant.torque_constant;
  p.alpha = s.alpha();
  p.x = s.x();
  p.state_delay = mean_delay_samples(s.network.state_delay);
  p.command_delay = mean_delay_samples(s.network.command_delay);
  p.faults = seg.faults;
  try {
    const LoopParams lp = LoopParams::from(s);
    check_analysis_range(lp);
    const auto m = memo.get(lp, [](const LoopParams& q) { return max_modulus(outer_poles(q)); });
    if (!m) {
      p.verdict = "outside the analysis range";
      p.note = kBudgetSpent;
      return p;
    }
    p.max_pole_modulus = *m;
    p.growth_rate = std::log(*m);
    p.verdict = *m < 1.0 - kStabilityTolerance ? "stable" : "unstable";
  } catch (const std::invalid_argument& e) {
    p.verdict = "outside the analysis range";
    p.note = e.what();
  }
  return p;
}

std::vector<SegmentPrediction> predict_segments(const Scenario& s) {
  std::vector<SegmentPrediction> out;
  LoopMemo<double> memo;
  for (const TimelineSegment& seg : timeline_segments(s)) out.push_back(predict_segment(seg, memo));
  return out;
}

nlohmann::json segments_json(const std::vector<SegmentPrediction>& segs) {
  using json = nlohmann::json;
  json a = json::array();
  const auto finite = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? json(*v) : json(nullptr);
  };
  for (const auto& p : segs) {
    json j{{"from", p.from},
           {"to", p.to},
           {"k_from", p.k_from},
           {"k_to", p.k_to},
           {"inertia", p.inertia},
           {"torque_constant", p.torque_constant},
           {"alpha", p.alpha},
           {"x", p.x},
           {"state_delay_samples", p.state_delay},
           {"command_delay_samples", p.command_delay},
           {"loop_delay_samples", p.loop_delay()},
           {"max_pole_modulus", finite(p.max_pole_modulus)},
           {"growth_rate_per_sample", finite(p.growth_rate)},
           {"verdict", p.verdict},
           {"faults", p.faults}};
    if (!p.note.empty()) j["note"] = p.note;
    a.push_back(j);
  }
  return a;
}

std::string prediction_line(const std::vector<SegmentPrediction>& segs) {
  char buf[256];
  std::string out;
  double max_x = 0.0, max_p = 0.0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto& p = segs[i];
    max_x = std::max(max_x, p.x);
    if (p.max_pole_modulus) max_p = std::max(max_p, *p.max_pole_modulus);
    if (!p.unstable()) continue;
    // Consecutive unstable segments read as one span.
    std::size_t j = i;
    while (j + 1 < segs.size() && segs[j + 1].unstable()) ++j;
    char until[32] = "";
    if (j + 1 < segs.size()) std::snprintf(until, sizeof until, " to %.2f s", segs[j].to);
    std::snprintf(buf, sizeof buf, "%spredicted unstable from %.2f s%s (x = %.3g, max|p| = %.6g, loop delay %.3g samples)",
                  out.empty() ? "" : "; ", p.from, until, p.x, *p.max_pole_modulus, p.loop_delay());
    out += buf;
    for (std::size_t m = i + 1; m <= j; ++m) {
      max_x = std::max(max_x, segs[m].x);
      if (segs[m].max_pole_modulus) max_p = std::max(max_p, *segs[m].max_pole_modulus);
    }
    i = j;
  }
  if (!out.empty()) return out;
  const bool all_known = std::all_of(segs.begin(), segs.end(), [](const SegmentPrediction& p) { return p.max_pole_modulus.has_value(); });
  if (!all_known) return "predicted per segment: outside the analysis range in part of the run";
  std::snprintf(buf, sizeof buf, "predicted stable in %s (max x = %.3g, max|p| = %.10g)",
                segs.size() == 1 ? "the one segment" : ("all " + std::to_string(segs.size()) + " segments").c_str(), max_x,
                max_p);
  return buf;
}

}  // namespace doblab::analysis
