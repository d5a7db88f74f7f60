// doblab demo: the lab's point on the paper's Fig. 6 regulation case — predict with the
// discrete-time analysis, observe in the three-process loop over Fast DDS, and check the
// distributed lockstep run against the in-process reference.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "launch/process.hpp"
#include "core/analysis/analyzer.hpp"
#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"

namespace doblab::cli {

namespace {

std::string intervals_text(const std::vector<analysis::StableInterval>& intervals) {
  if (intervals.empty()) return "none";
  std::ostringstream o;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    o << (i ? " ∪ " : "") << "(" << intervals[i].lo << ", ";
    if (intervals[i].hi) {
      o << *intervals[i].hi << ")";
    } else {
      o << "∞)";
    }
  }
  return o.str();
}

void print_prediction(const Scenario& s) {
  const analysis::AnalysisResult r = analysis::analyze(s);
  std::printf("1) predict (doblab analyze): x = αgT_s = %.4g; inner pole %.4g%+.4gj (%s%s); outer loop %s, max |pole| %.6f\n",
              r.x, r.inner.pole.real(), r.inner.pole.imag(), r.inner.stable ? "stable" : "UNSTABLE",
              r.inner.oscillatory ? ", oscillatory" : "", r.outer.stable ? "stable" : "UNSTABLE",
              r.outer.max_pole_modulus);
  std::cout << "   stable α at g_DOb = " << s.controller.dob_bandwidth << ": " << intervals_text(r.alpha_intervals)
            << "   (continuous-time Eq. 6: α > " << r.continuous.eq6_alpha_min << ", no upper end)\n"
            << "   stable g_DOb at α = " << r.alpha << ": " << intervals_text(r.g_intervals) << "\n"
            << "   verdict: " << (r.flags.empty() ? "every constraint met" : std::to_string(r.flags.size()) + " failing")
            << "\n";
  for (const auto& f : r.flags) std::cout << "   ✗ " << f << "\n";
}

}  // namespace

int cmd_demo(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "usage: doblab demo [--set key.path=value]...\n\n"
                 "The paper's Fig. 6 regulation case: the discrete-time prediction, then the loop run as\n"
                 "three processes over Fast DDS (doblab run), then the check that the distributed\n"
                 "lockstep run equals the in-process simulation bit for bit.\n";
    return 0;
  }
  const std::string config = doblab::data_file("config/paper/fig6_regulation.yaml");
  Args run_args{config};
  run_args.insert(run_args.end(), args.begin(), args.end());
  const ScenarioArgs parsed = parse_scenario_args(run_args);
  if (!parsed.out) run_args.push_back("--force");  // its default directory is the demo's own
  const Scenario s = load_scenario(config, parsed.overrides);
  std::cout << "doblab demo: paper Fig. 6 regulation (" << config << ")\n\n";
  print_prediction(s);

  std::cout << "\n2) observe (doblab run: plant, controller, monitor over Fast DDS)\n";
  const std::string run_dir = parsed.out.value_or(s.output_dir + "/" + s.name + "-run");
  const int rc = cmd_run(run_args);
  if (rc != 0) return rc;

  if (s.mode == TimingMode::lockstep) {
    const std::string sim_dir = run_dir + "/simulate";
    Args sim_args{config, "--out", sim_dir, "--force"};  // the demo's own directory
    for (const auto& o : parsed.overrides) {
      sim_args.push_back("--set");
      sim_args.push_back(o);
    }
    std::cout << "\n3) reference (doblab simulate, in process)\n";
    const int sim_rc = cmd_simulate(sim_args);
    if (sim_rc != 0) return sim_rc;
    const bool same = read_text_file(sim_dir + "/trajectory.csv") == read_text_file(run_dir + "/trajectory.csv");
    std::cout << "   distributed lockstep run == in-process simulation, bit for bit: " << (same ? "yes" : "NO") << "\n";
    return same ? 0 : 1;
  }
  return 0;
}

}  // namespace doblab::cli
