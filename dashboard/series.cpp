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

}  // namespace doblab::dashboard
