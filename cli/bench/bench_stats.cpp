#include "cli/bench/bench_stats.hpp"

#include <algorithm>
#include <cmath>

namespace doblab::bench {

using nlohmann::json;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

double median_at(const std::vector<json>& reps, const std::string& ptr) {
  std::vector<double> v;
  const json::json_pointer p(ptr);
  for (const auto& r : reps) {
    if (r.contains(p) && r.at(p).is_number()) v.push_back(r.at(p).get<double>());
  }
  return median(v);
}

double sum_at(const std::vector<json>& reps, const std::string& ptr) {
  double s = 0.0;
  bool any = false;
  const json::json_pointer p(ptr);
  for (const auto& r : reps) {
    if (r.contains(p) && r.at(p).is_number()) {
      s += r.at(p).get<double>();
      any = true;
    }
  }
  return any ? s : std::nan("");
}

double ratio(double a, double b) { return (std::isfinite(a) && std::isfinite(b) && b != 0.0) ? a / b : std::nan(""); }

const std::vector<std::string> kPctKeys{"p50", "p90", "p99", "p99_9", "max"};

json median_pct(const std::vector<json>& reps, const std::string& ptr) {
  json j;
  for (const auto& k : kPctKeys) j[k] = num_or_null(median_at(reps, ptr + "/" + k));
  return j;
}

}  // namespace doblab::bench
