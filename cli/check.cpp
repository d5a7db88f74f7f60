// doblab check SCENARIO|DIR... [--mode simulate|run] [--out DIR] [--set key=value]... [--timeout S]
// Runs each scenario and evaluates its `expect:` (core/scenario/expectations.hpp) against the run directory.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "cli/check_chaos.hpp"
#include "cli/check_runs.hpp"
#include "cli/commands.hpp"
#include "core/analysis/workspace.hpp"
#include "cli/options.hpp"
#include "launch/process.hpp"
#include "core/scenario/config.hpp"
#include "core/study/expectation_check.hpp"
#include "core/rundir/run_output.hpp"
#include "core/base/utf8.hpp"

namespace doblab::cli {

static const char* kCheckHelp =
    "usage: doblab check SCENARIO|DIR... [--mode simulate|run] [--out DIR] [--timeout S]\n"
    "                    [--set key.path=value]...\n"
    "       doblab check --chaos N [--seed S] [SCENARIO] [--out DIR] [--timeout S] [--set ...]\n"
    "\n"
    "Runs each scenario (a DIR stands for its *.yaml files) and checks its `expect:` block\n"
    "(docs/faults.md): bounds on summary.json figures, windows of trajectory.csv, event counts of\n"
    "events.jsonl, and the per-segment prediction of the fault timeline. Prints a table\n"
    "(scenario, expectation, expected, observed, result) and writes DIR/check.json; each run goes\n"
    "to DIR/<file name> (DIR defaults to runs/check).\n"
    "\n"
    "  --mode simulate  in this process, as `doblab simulate` (default)\n"
    "  --mode run       each scenario as `doblab run` (plant, controller, monitor over Fast DDS);\n"
    "                   pass --set network.domain=N to choose the domain\n"
    "  --timeout S      per run in --mode run, seconds (default 300)\n"
    "  --set K=V        applied to every scenario\n"
    "\n"
    "  --chaos N        instead: N random valid fault timelines (every fault kind, overlapping\n"
    "                   windows, process faults, hot standby; docs/faults.md) on SCENARIO (default:\n"
    "                   a built-in 400-sample base), each as `doblab simulate` and as a lockstep\n"
    "                   `doblab run`; passes when every run equals its simulation byte for byte\n"
    "                   (trajectory.csv, fault and watchdog events) and says deterministic: true.\n"
    "                   DIR defaults to runs/chaos; DIR/chaos.json lists each timeline\n"
    "  --seed S         the generator's seed for --chaos (default 1): timeline i of seed S is the\n"
    "                   same on every machine\n"
    "\n"
    "Every scenario is loaded and validated before any runs. Exit 0 when every expectation holds,\n"
    "1 when one fails (or a run fails), 2 on bad input (a file that does not load, a scenario\n"
    "without expect:, an unknown key).\n";

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct CheckArgs {
  std::vector<std::string> inputs;
  std::string mode = "simulate";
  std::string out = "runs/check";
  std::vector<std::string> overrides;
  double timeout = 300.0;
  bool help = false;
  std::uint64_t chaos = 0;  // > 0: the random-timeline property (check_chaos.hpp)
  std::uint64_t seed = 1;
  bool out_given = false;
};

CheckArgs parse_check_args(const Args& args) {
  CheckArgs a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&]() {
      if (i + 1 >= args.size()) throw UsageError(s + " needs a value");
      return args[++i];
    };
    if (s == "-h" || s == "--help") {
      a.help = true;
    } else if (s == "--mode") {
      a.mode = value();
      if (a.mode != "simulate" && a.mode != "run") {
        throw UsageError("--mode must be simulate or run, got '" + printable(a.mode) + "'");
      }
    } else if (s == "--out") {
      a.out = value();
      a.out_given = true;
      if (a.out.empty()) throw UsageError("--out needs a directory");
    } else if (s == "--chaos") {
      a.chaos = static_cast<std::uint64_t>(parse_integer("--chaos", value(), 1, 100000));
    } else if (s == "--seed") {
      a.seed = static_cast<std::uint64_t>(parse_integer("--seed", value(), 0, std::int64_t{1} << 53));
    } else if (s == "--set") {
      a.overrides.push_back(value());
    } else if (s.rfind("--set=", 0) == 0) {
      a.overrides.push_back(s.substr(6));
    } else if (s == "--timeout") {
      const std::string v = value();
      a.timeout = parse_double("--timeout", v);
      if (!(a.timeout >= 1.0 && a.timeout <= 86400.0)) throw UsageError("--timeout must be in [1, 86400] s, got " + v);
    } else if (s.rfind("-", 0) == 0) {
      throw UsageError("unknown option '" + printable(s) + "'");
    } else {
      a.inputs.push_back(s);
    }
  }
  if (a.chaos > 0) {
    if (a.inputs.size() > 1) throw UsageError("--chaos takes at most one SCENARIO (the base), got " + std::to_string(a.inputs.size()));
    if (a.mode != "simulate") throw UsageError("--chaos runs both simulate and run; --mode does not apply");
    if (!a.out_given) a.out = "runs/chaos";
    return a;
  }
  if (!a.help && a.inputs.empty()) throw UsageError("missing SCENARIO or DIR");
  return a;
}

// A DIR stands for its *.yaml and *.yml files, in name order.
std::vector<std::string> scenario_files(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> here;
      for (const auto& e : fs::directory_iterator(in, ec)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".yaml" || ext == ".yml")) here.push_back(e.path().string());
      }
      if (ec) throw ConfigError(printable(in) + ": cannot list the directory: " + ec.message());
      if (here.empty()) throw ConfigError(printable(in) + ": no scenario files (*.yaml, *.yml) in the directory");
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::exists(in, ec)) {
      files.push_back(in);
    } else {
      throw ConfigError(printable(in) + ": no such file or directory");
    }
  }
  return files;
}

struct Checked {
  std::string file;
  Scenario scenario;
  std::string run_dir;
  std::string log;
  std::vector<ExpectationResult> results;
  bool pass() const {
    return std::all_of(results.begin(), results.end(), [](const ExpectationResult& r) { return r.pass; });
  }
};

bool has_expectations(const Scenario& s) {
  return s.expect.present || std::any_of(s.axes.begin(), s.axes.end(), [](const AxisParams& a) { return a.expect.present; });
}

// Each joint's axes[i].expect against its figures, rows and decoupled prediction at M_ii(q0)
// (docs/design.md §12), each result named axes[i].….
std::vector<ExpectationResult> evaluate_joints(const Scenario& s, const std::string& dir) {
  std::vector<ExpectationResult> out;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    if (!s.axes[i].expect.present) continue;
    Scenario joint = analysis::decoupled_joint(s, i, analysis::joint_range(s, i).inertia_initial);
    joint.expect = s.axes[i].expect;
    for (ExpectationResult r : evaluate(joint, observe_run(joint, dir, i))) {
      r.expectation = "axes[" + std::to_string(i) + "]." + r.expectation;
      out.push_back(std::move(r));
    }
  }
  return out;
}

// `doblab simulate` in this process (the same code), its report kept in `log`.
ExpectationResult simulate_into(const Checked& c, const CheckArgs& a) {
  const InProcessExit e = simulate_in_process(with_sets({c.file, "--out", c.run_dir, "--force"}, a.overrides), c.log);
  return ExpectationResult{"simulate", "exit 0", e.describe(), e.code == 0};
}

// `doblab run` as a child process (an argv, never a shell line), bounded by `timeout`.
ExpectationResult run_into(const Checked& c, const CheckArgs& a) {
  ExpectationResult r{"run", "exit 0", "", false};
  const ChildExit f = doblab_child(with_sets({"run", c.file, "--out", c.run_dir, "--force"}, a.overrides), c.log, a.timeout);
  if (f.timed_out) {
    r.observed = "timed out after " + std::to_string(static_cast<long long>(a.timeout)) + " s";
  } else if (f.exit_code >= 0) {
    r.observed = "exit " + std::to_string(f.exit_code);
    r.pass = f.exit_code == 0;
  } else {
    r.observed = f.signal ? "killed by signal " + std::to_string(f.signal) : "ended abnormally";
  }
  return r;
}

std::string fit(const std::string& s, std::size_t width) {
  return s.size() <= width ? s + std::string(width - s.size(), ' ') : s.substr(0, width - 3) + "...";
}

void print_table(const std::vector<Checked>& all) {
  std::size_t wn = 8, we = 11, wx = 8, wo = 8;
  for (const auto& c : all) {
    wn = std::max(wn, c.scenario.name.size());
    for (const auto& r : c.results) {
      we = std::max(we, r.expectation.size());
      wx = std::max(wx, r.expected.size());
      wo = std::max(wo, r.observed.size());
    }
  }
  wn = std::min<std::size_t>(wn, 40);
  we = std::min<std::size_t>(we, 44);
  wx = std::min<std::size_t>(wx, 34);
  wo = std::min<std::size_t>(wo, 40);
  std::cout << fit("scenario", wn) << "  " << fit("expectation", we) << "  " << fit("expected", wx) << "  "
            << fit("observed", wo) << "  result\n";
  for (const auto& c : all) {
    for (const auto& r : c.results) {
      std::cout << fit(c.scenario.name, wn) << "  " << fit(r.expectation, we) << "  " << fit(r.expected, wx) << "  "
                << fit(r.observed, wo) << "  " << (r.pass ? "pass" : "FAIL") << "\n";
    }
  }
}

}  // namespace

int cmd_check(const Args& args) {
  const CheckArgs a = parse_check_args(args);
  if (a.help) {
    std::cout << kCheckHelp;
    return 0;
  }
  if (a.chaos > 0) {
    ChaosArgs c;
    if (!a.inputs.empty()) c.base = a.inputs.front();
    c.count = a.chaos;
    c.seed = a.seed;
    c.out = a.out;
    c.overrides = a.overrides;
    c.timeout = a.timeout;
    return check_chaos(c);
  }
  // Every scenario loads and has expectations before anything runs (bad input: exit 2).
  std::vector<Checked> all;
  for (const std::string& file : scenario_files(a.inputs)) {
    Checked c;
    c.file = file;
    c.scenario = load_scenario(file, a.overrides);
    if (a.mode == "run") require_one_axis(c.scenario, "doblab check --mode run");
    if (!has_expectations(c.scenario)) {
      throw ConfigError(printable(file) + ": expect: is missing (doblab check needs the expectations of a scenario; "
                        "see docs/faults.md)");
    }
    all.push_back(std::move(c));
  }
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw std::runtime_error("cannot create " + a.out + ": " + ec.message());
  std::set<std::string> used;
  for (auto& c : all) {
    std::string stem = fs::path(c.file).stem().string();
    std::string name = stem;
    for (int i = 2; used.count(name); ++i) name = stem + "-" + std::to_string(i);
    used.insert(name);
    c.run_dir = a.out + "/" + name;
    c.log = a.out + "/" + name + ".log";
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    Checked& c = all[i];
    std::cerr << "doblab check: [" << i + 1 << "/" << all.size() << "] " << c.scenario.name << " (" << a.mode << ")\n";
    fs::create_directories(c.run_dir, ec);
    for (const char* f : {"summary.json", "trajectory.csv", "events.jsonl"}) fs::remove(c.run_dir + "/" + f, ec);
    const ExpectationResult ran = a.mode == "run" ? run_into(c, a) : simulate_into(c, a);
    if (!ran.pass || a.mode == "run") c.results.push_back(ran);
    Observation o;
    try {
      o = observe_run(c.scenario, c.run_dir);
    } catch (const LineTooLong& e) {  // events.jsonl is read a bounded line at a time
      std::cerr << "doblab check: " << printable(e.what()) << " (not an events.jsonl of doblab)\n";
      return 2;
    }
    const auto results = evaluate(c.scenario, o);
    c.results.insert(c.results.end(), results.begin(), results.end());
    if (c.scenario.robot) {
      const auto joints = evaluate_joints(c.scenario, c.run_dir);
      c.results.insert(c.results.end(), joints.begin(), joints.end());
    }
  }
  print_table(all);
  std::size_t passed = 0, failed = 0, scenarios_failed = 0;
  json list = json::array();
  for (const auto& c : all) {
    json results = json::array();
    for (const auto& r : c.results) {
      (r.pass ? passed : failed) += 1;
      results.push_back({{"expectation", r.expectation}, {"expected", r.expected}, {"observed", r.observed}, {"pass", r.pass}});
    }
    if (!c.pass()) ++scenarios_failed;
    list.push_back({{"file", c.file},
                    {"name", c.scenario.name},
                    {"about", c.scenario.about},
                    {"run_dir", c.run_dir},
                    {"log", c.log},
                    {"pass", c.pass()},
                    {"results", results}});
  }
  write_json(a.out + "/check.json", json{{"command", "check"},
                                         {"mode", a.mode},
                                         {"pass", failed == 0},
                                         {"expectations_passed", passed},
                                         {"expectations_failed", failed},
                                         {"scenarios", all.size()},
                                         {"scenarios_failed", scenarios_failed},
                                         {"results", list}});
  std::cout << passed << " of " << passed + failed << " expectations hold; " << all.size() - scenarios_failed << " of "
            << all.size() << " scenarios pass (" << a.mode << "); wrote " << a.out << "/check.json\n";
  return failed == 0 ? 0 : 1;
}

}  // namespace doblab::cli
