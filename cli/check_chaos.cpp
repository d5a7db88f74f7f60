#include "cli/check_chaos.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/check_runs.hpp"
#include "cli/options.hpp"
#include "core/scenario/chaos_timeline.hpp"
#include "core/scenario/config.hpp"
#include "core/base/json_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/rundir/run_output.hpp"
#include "core/base/utf8.hpp"

namespace doblab::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::size_t kMaxLine = 1 << 16;

struct Case {
  std::uint64_t index = 0;
  ChaosTimeline timeline;
  std::string dir;
  std::vector<std::string> overrides;  // the user's, then the timeline's
};

// `doblab simulate` in this process into DIR/simulate, its report in DIR/simulate.log.
int simulate_case(const std::string& base, const Case& c) {
  return simulate_in_process(with_sets({base, "--out", c.dir + "/simulate", "--force"}, c.overrides), c.dir + "/simulate.log").code;
}

ChildExit run_case(const std::string& base, const Case& c, double timeout) {
  return doblab_child(with_sets({"run", base, "--out", c.dir + "/run", "--force"}, c.overrides), c.dir + "/run.log", timeout);
}

// The first line where two files differ ("" when they are equal), named by its k (first field).
std::string first_difference(const std::string& a, const std::string& b) {
  LineReader ra(a, kMaxLine), rb(b, kMaxLine);
  if (!ra.is_open() || !rb.is_open()) return std::string("missing ") + (ra.is_open() ? b : a);
  std::string_view la, lb;
  for (;;) {
    const auto sa = ra.next(la);
    std::string line_a(la);
    const auto sb = rb.next(lb);
    if (sa == LineReader::Status::end && sb == LineReader::Status::end) return "";
    if (sa != sb || line_a != lb) {
      const std::string row = sa == LineReader::Status::end ? std::string(lb) : line_a;
      return "line " + std::to_string(ra.number()) + " (k " + row.substr(0, row.find(',')) + ")";
    }
  }
}

// The plant's fault and watchdog events as "k kind fault" lines, in order (fault_hold is the
// run's handshake with the launcher, not a fault).
std::vector<std::string> plant_fault_events(const std::string& path) {
  std::vector<std::string> out;
  LineReader r(path, kMaxLine);
  std::string_view line;
  while (r.is_open() && r.next(line) == LineReader::Status::line) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object() || j.value("source", "") != "plant") continue;
    const std::string kind = j.value("kind", "");
    if ((kind.rfind("fault", 0) != 0 && kind.rfind("watchdog", 0) != 0) || kind == "fault_hold") continue;
    const json& d = j.contains("detail") ? j["detail"] : json();
    out.push_back(j.value("k", json()).dump() + " " + kind + " " +
                  (d.is_object() && d.contains("fault") ? d["fault"].dump() : "-"));
  }
  return out;
}

bool run_deterministic(const std::string& dir) {
  const JsonFile f = read_json_object_file(dir + "/summary.json");
  return !f.error && f.value["deterministic"].is_boolean() && f.value["deterministic"].get<bool>();
}

// What differs between the two sides of one case (empty: equal).
std::vector<std::string> compare(const Case& c, int sim_code, const ChildExit& run) {
  std::vector<std::string> why;
  if (sim_code != 0) why.push_back("simulate exit " + std::to_string(sim_code) + " (see simulate.log)");
  if (!run.ok()) why.push_back("run " + run.describe() + " (see run.log)");
  if (!why.empty()) return why;
  const std::string sim = c.dir + "/simulate", rn = c.dir + "/run";
  if (const std::string d = first_difference(sim + "/trajectory.csv", rn + "/trajectory.csv"); !d.empty()) {
    why.push_back("trajectory.csv differs from " + d);
  }
  if (plant_fault_events(sim + "/events.jsonl") != plant_fault_events(rn + "/events.jsonl")) {
    why.push_back("the plant's fault/watchdog events differ");
  }
  if (!run_deterministic(rn)) why.push_back("the run's summary.json does not say deterministic: true");
  return why;
}

std::string prepare_base(const ChaosArgs& a) {
  if (a.base) return *a.base;
  const std::string path = a.out + "/chaos-base.yaml";
  std::ofstream(path) << kChaosBaseScenario;
  return path;
}

// The argvs that repeat one case (`doblab` first), for the report.
json reproduce(const std::string& base, const Case& c) {
  return json{{"simulate", with_sets({"doblab", "simulate", base, "--out", c.dir + "/simulate"}, c.overrides)},
              {"run", with_sets({"doblab", "run", base, "--out", c.dir + "/run"}, c.overrides)}};
}

json run_one(const ChaosArgs& a, const std::string& base, const Scenario& s, std::uint64_t index) {
  Case c{index, chaos_timeline(s, a.seed, index), a.out + "/chaos-" + std::to_string(a.seed) + "-" + std::to_string(index),
         a.overrides};
  for (const std::string& o : c.timeline.overrides()) c.overrides.push_back(o);
  std::error_code ec;
  fs::remove_all(c.dir, ec);
  fs::create_directories(c.dir, ec);
  if (ec) throw std::runtime_error("cannot create " + c.dir + ": " + ec.message());
  load_scenario(base, c.overrides);  // a timeline the loader refuses is a generator bug: exit 2
  const int sim_code = simulate_case(base, c);
  const ChildExit run = run_case(base, c, a.timeout);
  const std::vector<std::string> why = compare(c, sim_code, run);
  std::string kinds;
  for (const std::string& k : c.timeline.kinds) kinds += (kinds.empty() ? "" : " ") + k;
  std::cout << "chaos " << a.seed << "/" << index << (c.timeline.standby ? " standby" : "") << " ["
            << (kinds.empty() ? "no faults" : kinds) << "]: "
            << (why.empty() ? "run == simulate" : "DIFFERS: " + why.front()) << "\n";
  for (std::size_t i = 1; i < why.size(); ++i) std::cout << "    " << why[i] << "\n";
  return json{{"index", index},      {"dir", c.dir},          {"faults", c.timeline.faults},
              {"standby", c.timeline.standby}, {"equal", why.empty()}, {"differences", why},
              {"run_seconds", run.seconds}, {"reproduce", reproduce(base, c)}};
}

}  // namespace

int check_chaos(const ChaosArgs& a) {
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw std::runtime_error("cannot create " + a.out + ": " + ec.message());
  const std::string base = prepare_base(a);
  const Scenario s = load_scenario(base, a.overrides);
  require_one_axis(s, "doblab check --chaos");
  if (s.mode != TimingMode::lockstep) throw UsageError("--chaos checks lockstep runs: the base scenario has mode: realtime");
  if (s.samples() < 200) {
    throw UsageError("--chaos needs a base scenario of at least 200 samples (" + printable(base) + " has " +
                     std::to_string(s.samples()) + ")");
  }
  json cases = json::array();
  std::uint64_t equal = 0;
  for (std::uint64_t i = 0; i < a.count; ++i) {
    cases.push_back(run_one(a, base, s, i));
    if (cases.back()["equal"].get<bool>()) ++equal;
  }
  write_json(a.out + "/chaos.json", json{{"command", "check --chaos"}, {"seed", a.seed}, {"base", base},
                                         {"timelines", a.count}, {"equal", equal}, {"pass", equal == a.count},
                                         {"cases", cases}});
  std::cout << equal << " of " << a.count << " lockstep runs equal simulate (seed " << a.seed << "); wrote " << a.out
            << "/chaos.json\n";
  return equal == a.count ? 0 : 1;
}

}  // namespace doblab::cli
