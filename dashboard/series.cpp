#include "dashboard/series.hpp"

#include <algorithm>

namespace doblab::dashboard {

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> c{"k",       "t",       "q_ref", "q",       "current",  "current_applied",
                                          "tau_dis", "tau_hat", "latency_us", "misses", "late",   "watchdog",
                                          "lost",    "overruns", "ctrl_missed"};
  return c;
}

static nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json series_json(const std::vector<SeriesPoint>& pts) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& c : series_columns()) j[c] = nlohmann::json::array();
  for (const auto& p : pts) {
    j["k"].push_back(p.k);
    j["t"].push_back(p.t);
    j["q_ref"].push_back(num(p.q_ref));
    j["q"].push_back(num(p.q));
    j["current"].push_back(num(p.current));
    j["current_applied"].push_back(num(p.current_applied));
    j["tau_dis"].push_back(num(p.tau_dis));
    j["tau_hat"].push_back(num(p.tau_hat));
    j["latency_us"].push_back(num(p.latency_us));
    j["misses"].push_back(p.misses);
    j["late"].push_back(p.late);
    j["watchdog"].push_back(p.watchdog);
    j["lost"].push_back(p.lost);
    j["overruns"].push_back(p.overruns);
    j["ctrl_missed"].push_back(p.ctrl_missed);
  }
  const bool arm = std::any_of(pts.begin(), pts.end(), [](const SeriesPoint& p) { return std::isfinite(p.arm_q1); });
  if (arm) {
    j["arm_q1"] = nlohmann::json::array();
    j["arm_q2"] = nlohmann::json::array();
    for (const auto& p : pts) {
      j["arm_q1"].push_back(num(p.arm_q1));
      j["arm_q2"].push_back(num(p.arm_q2));
    }
  }
  return j;
}

std::string sse_message(const std::string& event, const std::string& data, std::int64_t id) {
  // SSE fields end at a newline: data must be one line (JSON dumps are).
  std::string out = "id: " + std::to_string(id) + "\nevent: " + event + "\ndata: ";
  for (char ch : data) out += (ch == '\n' || ch == '\r') ? ' ' : ch;
  out += "\n\n";
  return out;
}

std::vector<std::size_t> pick_evenly(std::size_t n, std::size_t m) {
  std::vector<std::size_t> idx;
  if (n == 0 || m == 0) return idx;
  if (m >= n) {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    return idx;
  }
  // i-th pick = ceil((i+1)·n/m) − 1: strictly increasing, the last is n − 1.
  idx.reserve(m);
  for (std::size_t i = 0; i < m; ++i) idx.push_back(((i + 1) * n + m - 1) / m - 1);
  return idx;
}

void LatencyStats::add(double us) {
  if (!std::isfinite(us) || us < 0.0) return;
  values_.push_back(us);
  max_ = std::max(max_, us);
  int bin = 0;
  if (us >= 1.0) bin = 1 + static_cast<int>(std::floor(std::log10(us) * kBinsPerDecade));
  bin = std::clamp(bin, 0, static_cast<int>(bins_.size()) - 1);
  ++bins_[static_cast<std::size_t>(bin)];
}

double LatencyStats::percentile(double p) const {
  if (values_.empty()) return 0.0;
  std::vector<double> v = values_;
  const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  const std::size_t i = std::min(v.size() - 1, r == 0 ? 0 : r - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

nlohmann::json LatencyStats::json() const {
  nlohmann::json edges = nlohmann::json::array();
  for (int i = 0; i <= kBinsPerDecade * kDecades; ++i) edges.push_back(std::pow(10.0, static_cast<double>(i) / kBinsPerDecade));
  return {{"edges_us", edges}, {"counts", bins_},       {"count", count()},
          {"p50", percentile(0.50)}, {"p99", percentile(0.99)}, {"max", max_}};
}

namespace {

// The rows M4 keeps with `buckets` buckets, sorted and unique.
std::vector<std::size_t> m4_rows(const std::vector<SeriesPoint>& pts, std::size_t buckets) {
  static constexpr double SeriesPoint::*kSignals[] = {&SeriesPoint::q_ref,   &SeriesPoint::q,
                                                      &SeriesPoint::current, &SeriesPoint::current_applied,
                                                      &SeriesPoint::tau_dis, &SeriesPoint::tau_hat,
                                                      &SeriesPoint::latency_us};
  std::vector<std::size_t> keep;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * pts.size() / buckets, hi = (b + 1) * pts.size() / buckets;  // [lo, hi)
    if (lo >= hi) continue;
    keep.push_back(lo);
    keep.push_back(hi - 1);
    for (const auto member : kSignals) {
      std::size_t imin = hi, imax = hi;  // NaN (no value) never wins
      for (std::size_t i = lo; i < hi; ++i) {
        const double v = pts[i].*member;
        if (std::isnan(v)) continue;
        if (imin == hi || v < pts[imin].*member) imin = i;
        if (imax == hi || v > pts[imax].*member) imax = i;
      }
      if (imin != hi) keep.push_back(imin);
      if (imax != hi) keep.push_back(imax);
    }
  }
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  return keep;
}

}  // namespace

std::vector<SeriesPoint> decimate_m4(const std::vector<SeriesPoint>& pts, std::size_t max_points) {
  if (pts.size() <= max_points) return pts;
  std::size_t buckets = std::max<std::size_t>(1, max_points / 4);
  std::vector<std::size_t> keep = m4_rows(pts, buckets);
  while (keep.size() > max_points && buckets > 1) {  // at most log2(max_points) rounds
    buckets /= 2;
    keep = m4_rows(pts, buckets);
  }
  // Rows left over (extremes that coincide) go to evenly spaced samples: the budget is used.
  if (keep.size() < max_points) {
    const std::vector<std::size_t> extremes = keep;  // sorted
    for (std::size_t i : pick_evenly(pts.size(), max_points)) {
      if (keep.size() >= max_points) break;
      if (!std::binary_search(extremes.begin(), extremes.end(), i)) keep.push_back(i);
    }
    std::sort(keep.begin(), keep.end());
  }
  std::vector<SeriesPoint> out;
  out.reserve(keep.size());
  for (std::size_t i : keep) out.push_back(pts[i]);
  return out;
}

}  // namespace doblab::dashboard
