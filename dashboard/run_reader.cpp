#include "dashboard/run_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/scenario/config.hpp"
#include "core/base/json_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/base/regular_file.hpp"
#include "core/base/utf8.hpp"

namespace doblab::dashboard {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_field(const std::string& text, const std::string& file, std::size_t line, const std::string& column) {
  if (text.empty() || text == "nan" || text == "NaN") return kNaN;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || end != text.c_str() + text.size() || errno == ERANGE) {  // a NUL ends no field
    throw RunDirError(file + ":" + std::to_string(line) + ": column '" + column + "': expected a number, got '" +
                      printable(text) + "'");
  }
  return v;
}

// A CSV table with a header row, columns by name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

// A FIFO or device where a run file belongs is named, never opened (it would block the server).
void require_regular_file(const std::string& path) {
  if (const auto why = regular_file_problem(path)) throw RunDirError(path + ": " + *why);
}

// summary.json, run.json: one JSON object, or nullopt when the file is absent.
std::optional<json> read_json_object(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  JsonFile f = read_json_object_file(path);  // bounded in size and depth
  if (f.error) throw RunDirError(path + ": " + *f.error);
  return std::move(f.value);
}

// The sample index of data row `row` (0-based) of `path`: a whole number in [0, 2^53).
std::int64_t sample_index(double v, const std::string& path, std::size_t row) {
  if (!(v >= 0.0 && v < 9007199254740992.0) || v != std::floor(v)) {
    throw RunDirError(path + ": data row " + std::to_string(row + 1) + ": k is not a sample index (a whole number >= 0)");
  }
  return static_cast<std::int64_t>(v);
}

// Each line of `path` with its 1-based number, read through one bounded buffer: a line longer
// than kMaxLine bytes (a sparse file's holes read as one endless line) is named, never held.
constexpr std::size_t kMaxLine = 1 << 16;
template <class F>
void for_each_line(const std::string& path, F&& f) {
  require_regular_file(path);
  LineReader in(path, kMaxLine);
  if (!in.is_open()) throw RunDirError(path + ": cannot read");
  std::string_view view;
  for (LineReader::Status st; (st = in.next(view)) != LineReader::Status::end;) {
    if (st == LineReader::Status::too_long) {
      throw RunDirError(path + ":" + std::to_string(in.number()) + ": a line of more than " + std::to_string(kMaxLine) + " bytes");
    }
    f(in.number(), std::string(view));
  }
}

Table read_csv(const std::string& path, const std::vector<std::string>& required) {
  Table t;
  bool header = false;
  for_each_line(path, [&](std::size_t n, const std::string& line) {
    if (!header) {
      header = true;
      t.header = split_csv(line);
      for (const auto& r : required) {
        if (t.col(r) < 0) throw RunDirError(path + ":1: header has no column '" + r + "'");
      }
      return;
    }
    if (line.empty() || line == "\r") return;
    const auto f = split_csv(line);
    if (f.size() != t.header.size()) {
      throw RunDirError(path + ":" + std::to_string(n) + ": expected " + std::to_string(t.header.size()) +
                        " fields, got " + std::to_string(f.size()));
    }
    std::vector<double> row(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) row[i] = parse_field(f[i], path, n, t.header[i]);
    t.rows.push_back(std::move(row));
  });
  if (!header) throw RunDirError(path + ":1: empty file (expected a header row)");
  return t;
}

std::vector<json> read_jsonl(const std::string& path) {
  std::vector<json> out;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return out;
  for_each_line(path, [&](std::size_t n, const std::string& line) {
    if (line.empty()) return;
    if (const auto deep = json_depth_problem(line)) throw RunDirError(path + ":" + std::to_string(n) + ": " + *deep);
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      throw RunDirError(path + ":" + std::to_string(n) + ": not a JSON object");
    }
    out.push_back(std::move(j));
  });
  return out;
}

}  // namespace

RunDirectory read_run_directory(const std::string& dir) {
  RunDirectory r;
  r.dir = dir;
  if (!fs::is_directory(dir)) throw RunDirError(dir + ": not a directory");
  const std::string traj = dir + "/trajectory.csv";
  if (!fs::exists(traj)) throw RunDirError(dir + ": no trajectory.csv (not a doblab run directory)");

  if (auto j = read_json_object(dir + "/summary.json")) r.summary = std::move(*j);
  if (fs::exists(dir + "/scenario.resolved.yaml")) {
    try {
      r.scenario = load_scenario(dir + "/scenario.resolved.yaml");
    } catch (const ConfigError& e) {
      r.scenario_error = e.what();
    }
  }
  if (auto j = read_json_object(dir + "/run.json")) r.run = std::move(*j);

  const Table t = read_csv(traj, {"k", "t", "q"});
  const int ck = t.col("k"), ct = t.col("t"), cq = t.col("q"), cr = t.col("q_ref"), ci = t.col("current"),
            ca = t.col("current_applied"), cd = t.col("tau_dis"), ch = t.col("tau_dis_hat");
  r.has_controller = cr >= 0 && ci >= 0;
  auto at = [](const std::vector<double>& row, int c) { return c < 0 ? kNaN : row[static_cast<std::size_t>(c)]; };
  r.points.reserve(t.rows.size());
  for (const auto& row : t.rows) {
    SeriesPoint p;
    p.k = sample_index(row[static_cast<std::size_t>(ck)], traj, r.points.size());
    p.t = row[static_cast<std::size_t>(ct)];
    p.q = row[static_cast<std::size_t>(cq)];
    p.q_ref = at(row, cr);
    p.current = at(row, ci);
    p.current_applied = at(row, ca);
    p.tau_dis = at(row, cd);
    p.tau_hat = at(row, ch);
    r.points.push_back(p);
  }
  std::sort(r.points.begin(), r.points.end(), [](const auto& a, const auto& b) { return a.k < b.k; });

  if (fs::exists(dir + "/timing.csv")) {
    const std::string path = dir + "/timing.csv";
    const Table tm = read_csv(path, {"k"});
    const int lk = tm.col("k"), ll = tm.col("command_latency_us"), lm = tm.col("deadline_miss"),
              lw = tm.col("watchdog"), la = tm.col("late");
    std::unordered_map<std::int64_t, std::size_t> row_of;
    for (std::size_t i = 0; i < tm.rows.size(); ++i) row_of[sample_index(tm.rows[i][static_cast<std::size_t>(lk)], path, i)] = i;
    std::int64_t misses = 0, late = 0;
    for (auto& p : r.points) {
      auto it = row_of.find(p.k);
      if (it != row_of.end()) {
        const auto& row = tm.rows[it->second];
        const double lat = at(row, ll);
        p.latency_us = (std::isfinite(lat) && lat >= 0.0) ? lat : kNaN;
        misses += at(row, lm) > 0.5;
        late += at(row, la) > 0.5;
        p.watchdog = at(row, lw) > 0.5 ? 1 : 0;
      }
      p.misses = misses;
      p.late = late;
    }
    r.has_timing = true;
  }
  // Telemetry lost: gaps in k.
  std::int64_t lost = 0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    if (i > 0) lost += std::max<std::int64_t>(0, r.points[i].k - r.points[i - 1].k - 1);
    r.points[i].lost = lost;
  }

  // Sample time: scenario, summary, or the t column.
  if (r.scenario) {
    r.sample_time = r.scenario->sample_time;
  } else if (r.summary.contains("scenario") && r.summary["scenario"].value("sample_time", 0.0) > 0.0) {
    r.sample_time = r.summary["scenario"]["sample_time"].get<double>();
  } else if (r.points.size() >= 2 && r.points[1].k != r.points[0].k) {
    r.sample_time = (r.points[1].t - r.points[0].t) / static_cast<double>(r.points[1].k - r.points[0].k);
  }

  auto t_of = [&](std::int64_t k) { return static_cast<double>(k) * r.sample_time; };
  for (auto& e : read_jsonl(dir + "/events.jsonl")) {
    json ev{{"k", e.value("k", std::int64_t{0})},
            {"source", e.value("source", std::string("?"))},
            {"kind", e.value("kind", std::string("?"))},
            {"detail", e.contains("detail") ? e["detail"] : json(nullptr)}};
    ev["t"] = t_of(ev["k"].get<std::int64_t>());
    r.events.push_back(std::move(ev));
  }
  for (auto& e : read_jsonl(dir + "/launcher.jsonl")) {
    const double t = e.value("t", 0.0);
    const auto k = r.sample_time > 0.0 ? static_cast<std::int64_t>(std::llround(t / r.sample_time)) : 0;
    json detail = e;
    detail.erase("kind");
    r.events.push_back(json{{"k", k}, {"t", t}, {"source", "launcher"}, {"kind", e.value("kind", std::string("?"))},
                            {"detail", detail}});
  }
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const json& a, const json& b) { return a["k"].get<std::int64_t>() < b["k"].get<std::int64_t>(); });
  return r;
}

std::vector<SeriesPoint> decimate_minmax(const std::vector<SeriesPoint>& pts, std::size_t max_points) {
  if (pts.size() <= max_points || max_points < 3) return pts;
  const std::size_t buckets = max_points / 3;
  std::vector<std::size_t> keep;
  keep.reserve(buckets * 3);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * pts.size() / buckets, hi = (b + 1) * pts.size() / buckets;  // [lo, hi)
    if (lo >= hi) continue;
    std::size_t imin = lo, imax = lo;
    for (std::size_t i = lo; i < hi; ++i) {
      if (pts[i].q < pts[imin].q) imin = i;
      if (pts[i].q > pts[imax].q) imax = i;
    }
    keep.push_back(std::min(imin, imax));
    keep.push_back(std::max(imin, imax));
    keep.push_back(hi - 1);
  }
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  std::vector<SeriesPoint> out;
  out.reserve(keep.size());
  for (std::size_t i : keep) out.push_back(pts[i]);
  return out;
}

LatencyStats latency_stats(const RunDirectory& r) {
  LatencyStats s;
  for (const auto& p : r.points) s.add(p.latency_us);
  return s;
}

}  // namespace doblab::dashboard
