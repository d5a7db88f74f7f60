// doblab sweep CONFIG --grid KEY=SPEC [--grid KEY=SPEC] [--observe simulate|run|none] [--jobs N]
//                     [--refine KEY] --out DIR [--set key=value]...
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "launch/process.hpp"
#include "cli/python_script.hpp"
#include "core/analysis/file_output.hpp"
#include "core/study/sweep.hpp"
#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"
#include "core/scenario/scenario.hpp"
#include "core/base/json_file.hpp"
#include "core/base/number_text.hpp"

#include <cmath>
#include <set>

namespace doblab::cli {

static const char* kSweepHelp =
    "usage: doblab sweep CONFIG --grid KEY=SPEC [--grid KEY=SPEC] [--observe simulate|run|none]\n"
    "                    [--jobs N] [--refine KEY] [--shard I/N] --out DIR [--set key.path=value]...\n"
    "       doblab sweep --merge DIR... --out DIR [--jobs N]\n"
    "\n"
    "Predict, then observe, over a 1-D or 2-D grid of config keys (docs/design.md §11,\n"
    "docs/analysis.md). For every point: the analysis (max|pole|, ln max|pole|, dominant zeta,\n"
    "omega_n, time constant, margins, verdict) and a simulate() run long enough to show the\n"
    "predicted growth or decay (14/|ln max|p|| samples, 2000..200000), its observed envelope\n"
    "growth rate and class, and whether they agree.\n"
    "\n"
    "  --grid KEY=SPEC   SPEC lo:hi:n (linear), lo:hi:n:log (geometric) or a,b,c; any config key\n"
    "                    (applied like --set); one or two grids\n"
    "  --observe MODE    simulate (default, in-process, parallel), run (each point observed by a\n"
    "                    distributed lockstep `doblab run` over Fast DDS, --jobs of them at once,\n"
    "                    each its own session on network.domain; records in DIR/runs/) or none\n"
    "                    (prediction only)\n"
    "  --jobs N          worker threads / concurrent runs (default: all cores)\n"
    "  --refine KEY      bisect the observed boundary along KEY (a grid key) wherever the observed\n"
    "                    class changes between neighbours, next to the predicted boundary\n"
    "  --out DIR         writes sweep.csv, sweep.json and sweep_map.png (plot needs\n"
    "                    /usr/bin/python3 with matplotlib)\n"
    "  --joint I         a robot (robot:): the joint whose decoupled loop at M_ii of the initial\n"
    "                    configuration is predicted and whose rows of the robot's simulate are\n"
    "                    observed; grid keys reach any joint: axes[1].controller.dob.bandwidth\n"
    "  --shard I/N       evaluate only grid points i with i mod N = I-1 (a deterministic slice, e.g.\n"
    "                    one task of a Slurm array); DIR/sweep.json then holds that slice's points\n"
    "\n"
    "doblab sweep --merge DIR... --out DIR [--jobs N] joins the N slices into the sweep.json,\n"
    "sweep.csv and map an unsharded run writes (boundaries and --refine made at the merge).\n"
    "\n"
    "Progress and ETA on stderr. Exit 0 when the sweep ran (disagreements are reported), 2 on\n"
    "bad options, 1 when an output cannot be written.\n";

namespace {

using analysis::Assignment;
using analysis::GridAxis;
using analysis::SweepPoint;

class Progress {
 public:
  Progress(std::string what, std::size_t total) : what_(std::move(what)), total_(total), tty_(::isatty(2) != 0) {}
  void tick() {
    const std::size_t done = ++done_;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (done != total_ && now - last_ < std::chrono::milliseconds(tty_ ? 200 : 5000)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
    const int width = 30;
    const int filled = static_cast<int>(width * double(done) / std::max<std::size_t>(total_, 1));
    std::string bar(static_cast<std::size_t>(filled), '=');
    bar.resize(width, ' ');
    std::fprintf(stderr, "%s%s [%s] %zu/%zu  %.2f/s  ETA %.0f s%s", tty_ ? "\r" : "", what_.c_str(), bar.c_str(), done,
                 total_, rate, eta, tty_ && done != total_ ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  std::string what_;
  std::size_t total_;
  bool tty_;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

// fn(i) for i in [0, n) on `jobs` threads (each index once).
void parallel_for(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<std::size_t>(jobs, n); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

// --observe run: the point's scenario as a lockstep `doblab run` (argv, never a shell line) in
// DIR/runs/NNNN, bounded by its own --timeout and, as a backstop, SIGTERM then SIGKILL of the
// `doblab run` process (its launcher stops its nodes on SIGTERM) 60 s later. The observation is
// the run's own summary.json (the monitor's envelope fit, equal to simulate's for a lockstep
// run, which is simulate bit for bit).
class RunObserver {
 public:
  RunObserver(std::string config, std::string runs_dir) : config_(std::move(config)), runs_dir_(std::move(runs_dir)) {}

  analysis::Observation operator()(const Scenario& s, const std::vector<std::string>& overrides) {
    if (s.mode != TimingMode::lockstep) throw std::runtime_error("--observe run needs mode: lockstep");
    char name[32];
    std::snprintf(name, sizeof name, "%04zu", next_++);
    const std::string dir = runs_dir_ + "/" + name;
    const double timeout = 75.0 + static_cast<double>(s.samples()) / 500.0;  // doblab run's default bound
    std::vector<std::string> argv{"run", config_, "--out", dir, "--force", "--timeout", std::to_string(timeout)};
    for (const auto& o : overrides) {
      argv.push_back("--set");
      argv.push_back(o);
    }
    const std::string log = dir + ".log";
    const pid_t pid = spawn_process(doblab::self_executable().string(), argv, log, log);
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout + 60.0);
    bool done = false;
    bool terminated = false;
    auto kill_at = deadline;
    while (!done) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid || (r < 0 && errno != EINTR)) {
        done = true;
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (!terminated && now > deadline) {
        ::kill(pid, SIGTERM);
        terminated = true;
        kill_at = now + std::chrono::seconds(15);
      } else if (terminated && now > kill_at) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        done = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (terminated) throw std::runtime_error("doblab run of " + dir + " exceeded " + std::to_string(timeout + 60.0) + " s");
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw std::runtime_error("doblab run of " + dir + " failed (" +
                               (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                                  : "signal " + std::to_string(WTERMSIG(status))) +
                               "); see " + log);
    const std::string text = read_text_file(dir + "/summary.json");
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.contains("observed")) throw std::runtime_error(dir + "/summary.json: no observation");
    analysis::Observation o;
    const auto& obs = j["observed"];
    if (obs["growth_rate_per_sample"].is_number()) o.rate = obs["growth_rate_per_sample"].get<double>();
    o.classification = obs.value("classification", std::string("unknown"));
    o.samples = j.value("samples", std::int64_t{0});
    o.diverged = j.value("diverged", false);
    o.run_dir = dir;
    return o;
  }

 private:
  std::string config_;
  std::string runs_dir_;
  std::atomic<std::size_t> next_{0};
};

// What `doblab sweep` was asked for, checked before any work.
struct SweepPlan {
  ScenarioArgs a;
  std::vector<GridAxis> axes;
  std::string observe;
  unsigned jobs = 1;
  std::optional<std::size_t> refine_axis;
  std::size_t total = 0;
  std::string dir;
  std::size_t shard = 0, shards = 0;  // --shard I/N (1-based; 0 = the whole grid)
  // The grid indices this run evaluates: all, or those with i mod N = I − 1.
  bool mine(std::size_t i) const { return shards == 0 || i % shards == shard - 1; }
};

// --shard I/N: 1 ≤ I ≤ N ≤ 10000.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto i = parse_finite_number(text.substr(0, slash == std::string::npos ? 0 : slash));
  const auto n = slash == std::string::npos ? std::nullopt : parse_finite_number(text.substr(slash + 1));
  const bool whole = i && n && *i == std::floor(*i) && *n == std::floor(*n);
  if (!whole || *i < 1 || *i > *n || *n > 10000) {
    throw UsageError("--shard: expected I/N with 1 <= I <= N <= 10000, got '" + text + "'");
  }
  return {static_cast<std::size_t>(*i), static_cast<std::size_t>(*n)};
}

std::vector<GridAxis> parse_axes(const std::vector<std::string>& rest) {
  std::vector<GridAxis> axes;
  for (std::size_t i = 0; i + 1 < rest.size(); ++i) {
    if (rest[i] != "--grid") continue;
    try {
      axes.push_back(analysis::parse_grid(rest[i + 1]));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  if (axes.empty()) throw UsageError("at least one --grid KEY=SPEC is needed");
  if (axes.size() > 2) throw UsageError("at most two --grid axes (a 1-D or 2-D sweep)");
  if (axes.size() == 2 && axes[0].key == axes[1].key) throw UsageError("the two --grid keys must differ");
  return axes;
}

SweepPlan parse_plan(ScenarioArgs a) {
  SweepPlan p;
  p.axes = parse_axes(a.rest);
  p.observe = flag_value(a.rest, "--observe").value_or("simulate");
  if (p.observe != "simulate" && p.observe != "run" && p.observe != "none")
    throw UsageError("--observe must be simulate, run or none, got '" + p.observe + "'");
  p.jobs = std::max(1u, std::thread::hardware_concurrency());
  if (const auto j = flag_value(a.rest, "--jobs")) {
    const double v = parse_double("--jobs", *j);
    if (!(v >= 1 && v <= 256 && v == std::floor(v))) throw UsageError("--jobs must be an integer in [1, 256], got " + *j);
    p.jobs = static_cast<unsigned>(v);
  }
  if (const auto r = flag_value(a.rest, "--refine")) {
    for (std::size_t i = 0; i < p.axes.size(); ++i)
      if (p.axes[i].key == *r) p.refine_axis = i;
    if (!p.refine_axis) throw UsageError("--refine " + *r + " is not one of the --grid keys");
    if (p.observe == "none") throw UsageError("--refine needs --observe simulate or run");
  }
  if (const auto s = flag_value(a.rest, "--shard")) std::tie(p.shard, p.shards) = parse_shard(*s);
  if (!a.out) throw UsageError("--out DIR is required");
  p.dir = *a.out;
  p.total = p.axes.size() == 1 ? p.axes[0].values.size() : p.axes[0].values.size() * p.axes[1].values.size();
  if (p.total > 100000) throw UsageError("at most 100000 grid points, got " + std::to_string(p.total));
  p.a = std::move(a);
  return p;
}

// --observe run: the points observed by lockstep runs in DIR/runs.
std::shared_ptr<RunObserver> observe_by_runs(const SweepPlan& p, const Scenario& base, analysis::SweepSetup& setup) {
  if (p.observe != "run") return nullptr;
  if (base.mode != TimingMode::lockstep) throw UsageError("--observe run needs mode: lockstep (the runs must equal simulate)");
  const std::string runs = p.dir + "/runs";
  std::error_code ec;
  std::filesystem::create_directories(runs, ec);
  if (ec) throw std::runtime_error("cannot create " + runs + ": " + ec.message());
  auto observer = std::make_shared<RunObserver>(p.a.config, runs);
  setup.observer = [observer](const Scenario& s, const std::vector<std::string>& o) { return (*observer)(s, o); };
  setup.divergence_bound = 1e6;  // the nodes reject |q|, |v| > 1e12 (sweep.hpp)
  return observer;
}

// Every grid point, in row-major order (axis 0 varies fastest).
std::vector<SweepPoint> evaluate_points(const SweepPlan& p, const analysis::SweepSetup& setup) {
  const std::size_t n0 = p.axes[0].values.size();
  auto assignment = [&](std::size_t i) {
    Assignment v{{p.axes[0].key, p.axes[0].values[i % n0]}};
    if (p.axes.size() == 2) v.emplace_back(p.axes[1].key, p.axes[1].values[i / n0]);
    return v;
  };
  std::vector<SweepPoint> points(p.total);
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < p.total; ++i) {
    if (p.mine(i)) indices.push_back(i);
  }
  Progress progress("sweep", indices.size());
  parallel_for(indices.size(), p.jobs, [&](std::size_t n) {
    const std::size_t i = indices[n];
    points[i] = analysis::evaluate_point(setup, assignment(i));
    progress.tick();
  });
  return points;
}

// Boundaries along the refine key (or axis 0): every pair of neighbours whose predicted
// (and, with --refine, observed) classes differ.
std::vector<analysis::Boundary> find_boundaries(const SweepPlan& p, const std::vector<SweepPoint>& points) {
  const auto& axes = p.axes;
  const std::size_t n0 = axes[0].values.size();
  const std::size_t along = p.refine_axis.value_or(0);
  const std::size_t other = along == 0 ? 1 : 0;
  const std::size_t n_along = axes[along].values.size();
  const std::size_t lines = axes.size() == 2 ? axes[other].values.size() : 1;
  auto index = [&](std::size_t k_along, std::size_t line) {
    if (axes.size() == 1) return k_along;
    return along == 0 ? k_along + line * n0 : line + k_along * n0;
  };
  std::vector<analysis::Boundary> boundaries;
  for (std::size_t line = 0; line < lines; ++line) {
    int branch = 0;
    for (std::size_t k = 0; k + 1 < n_along; ++k) {
      const SweepPoint& a = points[index(k, line)];
      const SweepPoint& b = points[index(k + 1, line)];
      if (!a.error.empty() || !b.error.empty()) continue;
      const bool predicted_change = a.predicted_stable != b.predicted_stable;
      const bool observed_change = p.refine_axis && definite_class(a.observed_class) &&
                                   definite_class(b.observed_class) &&
                                   unstable_class(a.observed_class) != unstable_class(b.observed_class);
      if (!predicted_change && !observed_change) continue;
      analysis::Boundary bd;
      if (axes.size() == 2) bd.fixed = {{axes[other].key, axes[other].values[line]}};
      bd.key = axes[along].key;
      bd.lo = axes[along].values[k];
      bd.hi = axes[along].values[k + 1];
      bd.branch = branch++;
      boundaries.push_back(bd);
    }
  }
  return boundaries;
}

void bisect_boundaries(const SweepPlan& p, const analysis::SweepSetup& setup, std::vector<analysis::Boundary>& boundaries) {
  Progress progress(p.refine_axis ? "refine" : "boundary", boundaries.size());
  parallel_for(boundaries.size(), p.jobs, [&](std::size_t i) {
    auto& b = boundaries[i];
    b.predicted = analysis::bisect_predicted(setup, b.fixed, b.key, b.lo, b.hi);
    if (p.refine_axis) b.observed = analysis::bisect_observed(setup, b.fixed, b.key, b.lo, b.hi, b.observations);
    analysis::explain_difference(setup, b);
    progress.tick();
  });
}

struct SweepCounts {
  std::size_t agree = 0, observed = 0, errors = 0;
};

// sweep.csv and sweep.json (every write checked).
SweepCounts write_outputs(const SweepPlan& p, const std::vector<SweepPoint>& points,
                          const std::vector<analysis::Boundary>& boundaries, double seconds) {
  std::error_code ec;
  std::filesystem::create_directories(p.dir, ec);
  if (ec) throw std::runtime_error("cannot create " + p.dir + ": " + ec.message());
  std::string csv = analysis::csv_header(p.axes);
  SweepCounts n;
  nlohmann::json jpoints = nlohmann::json::array();
  for (const auto& pt : points) {
    csv += analysis::csv_row(pt);
    jpoints.push_back(analysis::point_json(pt));
    if (!pt.error.empty()) ++n.errors;
    if (pt.observed) {
      ++n.observed;
      n.agree += pt.agree ? 1 : 0;
    }
  }
  nlohmann::json jaxes = nlohmann::json::array();
  for (const auto& ax : p.axes) jaxes.push_back({{"key", ax.key}, {"spec", ax.spec}, {"log", ax.log}, {"values", ax.values}});
  nlohmann::json jbound = nlohmann::json::array();
  for (const auto& b : boundaries) jbound.push_back(analysis::boundary_json(b));
  const nlohmann::json j{{"command", "sweep"},
                         {"config", p.a.config},
                         {"overrides", p.a.overrides},
                         {"observe", p.observe},
                         {"jobs", p.jobs},
                         {"axes", jaxes},
                         {"refine", p.refine_axis ? nlohmann::json(p.axes[*p.refine_axis].key) : nlohmann::json(nullptr)},
                         {"points", jpoints},
                         {"boundaries", jbound},
                         {"seconds", seconds},
                         {"points_per_second", seconds > 0 ? p.total / seconds : 0.0},
                         {"agreement", {{"observed", n.observed}, {"agree", n.agree}, {"errors", n.errors}}}};
  analysis::write_file_checked(p.dir + "/sweep.csv", csv);
  analysis::write_file_checked(p.dir + "/sweep.json", j.dump(2) + "\n");
  return n;
}

// The plan's identity in sweep.json: what a merge checks its shards agree on.
nlohmann::json plan_json(const SweepPlan& p) {
  nlohmann::json jaxes = nlohmann::json::array();
  for (const auto& ax : p.axes) jaxes.push_back({{"key", ax.key}, {"spec", ax.spec}});
  return {{"config", p.a.config},
          {"overrides", p.a.overrides},
          {"observe", p.observe},
          {"axes", jaxes},
          {"refine", p.refine_axis ? nlohmann::json(p.axes[*p.refine_axis].key) : nlohmann::json(nullptr)},
          {"total", p.total}};
}

// --shard I/N: DIR/sweep.json with this slice's points (each with its grid index); no
// boundaries and no map: `doblab sweep --merge` makes them from every slice.
void write_shard(const SweepPlan& p, const std::vector<SweepPoint>& points, double seconds) {
  std::error_code ec;
  std::filesystem::create_directories(p.dir, ec);
  if (ec) throw std::runtime_error("cannot create " + p.dir + ": " + ec.message());
  nlohmann::json jpoints = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!p.mine(i)) continue;
    nlohmann::json j = analysis::point_json(points[i]);
    j["index"] = i;
    jpoints.push_back(j);
  }
  const nlohmann::json j{{"command", "sweep"}, {"plan", plan_json(p)}, {"shard", {{"index", p.shard}, {"count", p.shards}}},
                         {"points", jpoints}, {"seconds", seconds}};
  analysis::write_file_checked(p.dir + "/sweep.json", j.dump(2) + "\n");
  std::cout << "doblab sweep: shard " << p.shard << "/" << p.shards << ": " << jpoints.size() << " of " << p.total
            << " points in " << seconds << " s; wrote " << p.dir << "/sweep.json (join the shards with doblab sweep "
            << "--merge DIR... --out DIR)\n";
}

std::string boundary_number(const std::optional<double>& v) {
  if (!v) return std::string("-");
  char t[32];
  std::snprintf(t, sizeof t, "%.10g", *v);
  return std::string(t);
}

void print_report(const SweepPlan& p, const SweepCounts& n, const std::vector<analysis::Boundary>& boundaries,
                  double seconds) {
  std::cout << "doblab sweep: " << p.total << " points in " << seconds << " s ("
            << (seconds > 0 ? p.total / seconds : 0.0) << " points/s, " << p.jobs << " jobs)";
  if (n.observed) std::cout << "; observed agrees with predicted at " << n.agree << "/" << n.observed;
  if (n.errors) std::cout << "; " << n.errors << " invalid points (see sweep.csv)";
  std::cout << "\n";
  for (const auto& b : boundaries) {
    std::cout << "  boundary in " << b.key;
    for (const auto& [k, v] : b.fixed) std::cout << " at " << k << " = " << v;
    std::cout << " between " << b.lo << " and " << b.hi << ": predicted " << boundary_number(b.predicted);
    if (p.refine_axis) {
      std::cout << ", observed " << boundary_number(b.observed);
      if (b.predicted && b.observed)
        std::cout << " (" << 100.0 * (*b.observed - *b.predicted) / std::abs(*b.predicted) << " %, " << b.observations
                  << " runs)";
    }
    std::cout << "\n";
    if (!b.differs) continue;
    std::cout << "    observed and predicted differ by more than the bisection's resolution ("
              << 100.0 * analysis::kObservedResolution << " %): ";
    if (b.outside_model.empty()) {
      std::cout << "nothing this scenario configures is outside the linear model\n";
    } else {
      std::cout << "outside the linear model this scenario has";
      for (std::size_t i = 0; i < b.outside_model.size(); ++i) std::cout << (i ? "; " : " ") << b.outside_model[i];
      std::cout << "\n";
    }
  }
}

// sweep_map.png by scripts/plot_sweep.py (a warning, not a failure, when it cannot be drawn).
void render_map(const std::string& dir) {
  const std::string script = doblab::data_file("scripts/plot_sweep.py");
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::cerr << "doblab sweep: warning: " << python << " or " << script << " missing; map not rendered\n";
  } else {
    const auto plot = run_python_script(python, script, {std::filesystem::absolute(dir).string()});
    if (!plot.ok()) std::cerr << "doblab sweep: warning: map not rendered (" << script_failure(python, plot) << ")\n";
  }
  std::cout << "  wrote " << dir << "/{sweep.csv,sweep.json,sweep_map.png}\n";
}

}  // namespace

// One shard's sweep.json, checked to be a shard of the same plan as the first.
nlohmann::json read_shard(const std::string& dir, const nlohmann::json* first) {
  const JsonFile f = read_json_object_file(dir + "/sweep.json", 512u << 20);
  if (f.error) throw UsageError(dir + "/sweep.json: " + *f.error);
  const nlohmann::json& j = f.value;
  if (!j.contains("shard") || !j.contains("plan") || !j.contains("points") || !j["points"].is_array()) {
    throw UsageError(dir + "/sweep.json: not a shard of doblab sweep --shard I/N");
  }
  if (first && (j["plan"] != (*first)["plan"] || j["shard"]["count"] != (*first)["shard"]["count"])) {
    throw UsageError(dir + "/sweep.json: a shard of another sweep (config, --set, --grid, --observe, --refine or N differ)");
  }
  return j;
}

// The plan a shard's sweep.json records, for the merge into `out`.
SweepPlan plan_of(const nlohmann::json& plan, const std::string& out, unsigned jobs) {
  SweepPlan p;
  p.a.config = plan["config"].get<std::string>();
  p.a.overrides = plan["overrides"].get<std::vector<std::string>>();
  p.a.out = out;
  for (const auto& ax : plan["axes"]) p.axes.push_back(analysis::parse_grid(ax["key"].get<std::string>() + "=" + ax["spec"].get<std::string>()));
  p.observe = plan["observe"].get<std::string>();
  for (std::size_t i = 0; i < p.axes.size(); ++i) {
    if (plan["refine"].is_string() && p.axes[i].key == plan["refine"].get<std::string>()) p.refine_axis = i;
  }
  p.total = plan["total"].get<std::size_t>();
  p.dir = out;
  p.jobs = jobs;
  return p;
}

// doblab sweep --merge DIR... --out DIR [--jobs N]: the shards' points joined into the sweep an
// unsharded run writes (the boundaries, their refinement and the map made here).
int merge_sweep(const Args& args) {
  std::vector<std::string> dirs;
  std::optional<std::string> out;
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--out" && i + 1 < args.size()) {
      out = args[++i];
    } else if (args[i] == "--jobs" && i + 1 < args.size()) {
      jobs = static_cast<unsigned>(std::max(1.0, parse_double("--jobs", args[++i])));
    } else if (!args[i].empty() && args[i][0] == '-') {
      throw UsageError("--merge: unknown option '" + args[i] + "' (--merge DIR... --out DIR [--jobs N])");
    } else {
      dirs.push_back(args[i]);
    }
  }
  if (dirs.empty() || !out) throw UsageError("--merge needs the shards' directories and --out DIR");
  std::vector<nlohmann::json> shards;
  for (const auto& d : dirs) shards.push_back(read_shard(d, shards.empty() ? nullptr : &shards.front()));
  SweepPlan p = plan_of(shards.front()["plan"], *out, jobs);
  const std::size_t count = shards.front()["shard"]["count"].get<std::size_t>();
  std::vector<std::optional<SweepPoint>> slot(p.total);
  std::vector<std::string> keys;
  for (const auto& ax : p.axes) keys.push_back(ax.key);
  double seconds = 0.0;
  std::set<std::size_t> seen;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    if (!seen.insert(shards[s]["shard"]["index"].get<std::size_t>()).second) throw UsageError(dirs[s] + ": the same shard twice");
    seconds += shards[s].value("seconds", 0.0);
    for (const auto& j : shards[s]["points"]) slot.at(j.at("index").get<std::size_t>()) = analysis::point_from_json(j, keys);
  }
  if (seen.size() != count) {
    throw UsageError("--merge: " + std::to_string(seen.size()) + " of the " + std::to_string(count) + " shards given");
  }
  std::vector<SweepPoint> points;
  for (std::size_t i = 0; i < p.total; ++i) {
    if (!slot[i]) throw UsageError("--merge: grid point " + std::to_string(i) + " is in no shard");
    points.push_back(*slot[i]);
  }
  analysis::SweepSetup setup{p.a.config, p.a.overrides, p.observe != "none", {}};
  const Scenario base = load_scenario(p.a.config, p.a.overrides);
  const auto run_observer = observe_by_runs(p, base, setup);
  std::vector<analysis::Boundary> boundaries = find_boundaries(p, points);
  bisect_boundaries(p, setup, boundaries);
  const SweepCounts n = write_outputs(p, points, boundaries, seconds);
  print_report(p, n, boundaries, seconds);
  render_map(p.dir);
  return 0;
}

// A robot's sweep is about one joint (--joint I, docs/design.md §12): its decoupled loop at M_ii of
// the initial configuration predicted, its rows of the robot's simulate observed.
std::size_t sweep_joint(const Scenario& s, const SweepPlan& p) {
  const auto flag = flag_value(p.a.rest, "--joint");
  if (!s.robot) {
    if (flag) throw UsageError("--joint: the scenario has one axis (no robot:)");
    return 0;
  }
  if (p.observe == "run") throw UsageError("--observe run: a robot's sweep observes by simulate (docs/design.md §12)");
  if (!flag && s.axes.size() > 1) {
    throw UsageError(s.source_file + ": a robot of " + std::to_string(s.axes.size()) +
                     " axes: choose the joint to predict and observe with --joint 0.." + std::to_string(s.axes.size() - 1));
  }
  const double j = flag ? parse_double("--joint", *flag) : 0.0;
  if (!(j >= 0 && j < static_cast<double>(s.axes.size()) && j == std::floor(j))) {
    throw UsageError("--joint: expected a joint 0.." + std::to_string(s.axes.size() - 1) + ", got " + *flag);
  }
  return static_cast<std::size_t>(j);
}

int cmd_sweep(const Args& args) {
  if (!args.empty() && args[0] == "--merge") return merge_sweep(args);
  ScenarioArgs a = parse_scenario_args(args, {"--grid", "--observe", "--jobs", "--refine", "--shard", "--joint"}, {});
  if (a.help) {
    std::cout << kSweepHelp;
    return 0;
  }
  const SweepPlan p = parse_plan(std::move(a));
  analysis::SweepSetup setup{p.a.config, p.a.overrides, p.observe != "none", {}};
  const Scenario base = load_scenario(p.a.config, p.a.overrides);  // a bad CONFIG or --set: exit 2 before any work
  setup.joint = sweep_joint(base, p);
  const auto run_observer = observe_by_runs(p, base, setup);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SweepPoint> points = evaluate_points(p, setup);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (p.shards) {
    write_shard(p, points, seconds);
    return 0;
  }
  std::vector<analysis::Boundary> boundaries = find_boundaries(p, points);
  bisect_boundaries(p, setup, boundaries);
  const SweepCounts n = write_outputs(p, points, boundaries, seconds);
  print_report(p, n, boundaries, seconds);
  render_map(p.dir);
  if (!points.empty() && n.errors == points.size()) {  // nothing was predicted: the grid itself is bad input
    std::cerr << "doblab sweep: every one of the " << points.size() << " points is invalid (the reasons are in " << p.dir
              << "/sweep.csv)\n";
    return 2;
  }
  return 0;
}

}  // namespace doblab::cli
