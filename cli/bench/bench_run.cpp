#include "cli/bench/bench_run.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

namespace doblab::bench {

using nlohmann::json;

namespace {
// --profile: each node's thread profile, taken out of its end record (kept whole in "profile").
json node_profiles(json& r, const json& summary) {
  json p = json::object();
  for (const char* node : {"plant", "controller"}) {
    if (r.contains(node) && r[node].is_object() && r[node].contains("profile")) {
      p[node] = r[node]["profile"];
      r[node].erase("profile");
    }
  }
  if (summary.contains("monitor_profile")) p["monitor"] = summary["monitor_profile"];
  return p;
}
}  // namespace

json doblab_run(Context& ctx, const RunCase& c) {
  const std::string dir = ctx.fresh_dir(c.tag);
  const std::string out = dir + "/run";
  std::vector<std::string> args{"run", c.config.empty() ? ctx.config() : c.config, "--out", out, "--set",
                                "network.domain=" + std::to_string(ctx.run_domain())};
  std::vector<std::string> sets = c.sets;
  char d[32];
  std::snprintf(d, sizeof d, "%.9g", c.duration);
  sets.push_back(std::string("duration=") + d);
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  if (!c.monitor) args.push_back("--no-monitor");
  args.push_back("--no-calibration");  // the bench measures its own bare baseline, in the same run
  args.push_back("--match-timeout");
  args.push_back("15");
  args.push_back("--timeout");
  args.push_back(std::to_string(c.run_bound));
  if (ctx.plan().profile) args.push_back("--profile");
  args.insert(args.end(), c.extra.begin(), c.extra.end());
  const pid_t p = cli::spawn_process(ctx.doblab(), args, dir + "/launcher.log", dir + "/launcher.log");
  json beside;  // what `while_running` measured next to the run (the dashboard client)
  std::thread side;
  if (c.while_running) side = std::thread([&] { beside = c.while_running(dir + "/launcher.log"); });
  const cli::ChildExit f = Context::wait(p, c.run_bound + 15);
  if (side.joinable()) side.join();
  json j;
  if (f.ok()) {
    if (c.monitor) {
      j = json::parse(cli::read_text_file(out + "/summary.json"), nullptr, false);
      if (j.is_discarded()) j = json();
    } else {
      // Without the monitor the plant's end record is in its log (a robot's: joint 0's, whose
      // loop figures are the loop's).
      std::istringstream lines(cli::read_text_file(out + "/plant.log"));
      for (std::string line; std::getline(lines, line);) {
        for (const std::string marker : {"doblab-plant: done: ", "doblab-plant: done (axis 0): "}) {
          if (line.rfind(marker, 0) != 0) continue;
          const json parsed = json::parse(line.substr(marker.size()), nullptr, false);
          if (!parsed.is_discarded()) j = json{{"plant", parsed}, {"samples", parsed.value("samples", 0)}};
        }
      }
    }
  }
  if (j.is_object() && j.contains("robot") && j["axes"].is_array() && !j["axes"].empty()) {
    // A robot's summary: each joint's monitor summary; the plant's loop figures are joint 0's.
    json axes = json::array();
    for (const json& a : j["axes"]) axes.push_back({{"plant", a["plant"]}, {"timing", a["timing"]}});
    j["plant"] = j["axes"][0]["plant"];
    j["axes"] = axes;
  }
  const std::string why = cli::tail_of_file(dir + "/launcher.log", 800);
  std::filesystem::remove_all(dir);
  if (!f.ok() || !j.is_object() || !j.contains("plant") || !j["plant"].is_object()) {
    ctx.error("doblab " + c.tag + ": doblab run " + f.describe() + (f.ok() ? " but wrote no result" : "") + ": " + why);
    return json{{"error", f.describe()}};
  }
  json r;
  r["wall_seconds"] = f.seconds;
  r["samples"] = j.value("samples", 0);
  r["diverged"] = j.value("diverged", false);
  r["steps_per_second"] = j["plant"].value("steps_per_second", 0.0);
  r["loop_seconds"] = j["plant"].value("loop_seconds", 0.0);
  r["plant"] = j["plant"];
  if (!beside.is_null()) r["beside"] = beside;
  if (j.contains("timing")) r["timing"] = j["timing"];
  if (j.contains("controller")) r["controller"] = j["controller"];
  if (j.contains("robot")) r["axes"] = j["axes"];
  if (ctx.plan().profile) r["profile"] = node_profiles(r, j);
  if (r["diverged"].get<bool>()) ctx.error("doblab " + c.tag + ": the loop diverged (figures cover fewer samples)");
  return r;
}

}  // namespace doblab::bench
