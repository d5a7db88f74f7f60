// `doblab scenarios [--json]`: the shipped scenarios (config/paper/ and config/scenarios/ of the
// data directory: the source tree or <prefix>/share/doblab), each with the name it runs by and
// its `about:` line.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/install_layout.hpp"
#include "core/scenario/config.hpp"

namespace doblab::cli {

static const char* kScenariosHelp =
    "usage: doblab scenarios [--json]\n"
    "\n"
    "Lists the shipped scenarios: the name each runs by (doblab simulate NAME, doblab run NAME),\n"
    "its folder (paper: the paper's figures; scenarios: the fault/latency and several-axes\n"
    "library, docs/faults.md), the mode, the axes and its about: line. A file that does not load\n"
    "is listed with its error (exit 1).\n";

namespace {
// A scenario without `about:` (the paper's): its file's first comment line.
std::string first_comment(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  for (int n = 0; n < 20 && std::getline(in, line); ++n) {
    if (line.rfind("# ", 0) == 0) return line.substr(2);
  }
  return "";
}
}  // namespace

int cmd_scenarios(const Args& args) {
  bool json = false;
  for (const std::string& a : args) {
    if (a == "-h" || a == "--help") {
      std::cout << kScenariosHelp;
      return 0;
    }
    if (a != "--json") throw UsageError("unknown option '" + a + "' (see doblab scenarios --help)");
    json = true;
  }
  nlohmann::json list = nlohmann::json::array();
  bool all_load = true;
  for (const char* folder : {"paper", "scenarios"}) {
    const std::filesystem::path dir = data_file(std::string("config/") + folder);
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      nlohmann::json j{{"name", f.stem().string()}, {"folder", folder}, {"file", f.string()}};
      try {
        const Scenario s = load_scenario(f.string());
        j["mode"] = to_string(s.mode);
        j["axes"] = s.robot ? s.axes.size() : 1;
        j["about"] = s.about.empty() ? first_comment(f) : s.about;
      } catch (const std::exception& e) {
        j["error"] = e.what();
        all_load = false;
      }
      list.push_back(j);
    }
  }
  if (json) {
    std::cout << list.dump(2) << "\n";
    return all_load ? 0 : 1;
  }
  for (const auto& j : list) {
    std::string line = j["name"].get<std::string>();
    line.resize(std::max<std::size_t>(line.size() + 1, 30), ' ');
    line += j["folder"].get<std::string>() == "paper" ? "paper     " : "library   ";
    if (j.contains("error")) {
      line += "does not load: " + j["error"].get<std::string>();
    } else {
      const std::size_t axes = j["axes"].get<std::size_t>();
      line += j["mode"].get<std::string>() + (axes > 1 ? ", " + std::to_string(axes) + " axes" : "") + "  " +
              j["about"].get<std::string>();
    }
    std::cout << line << "\n";
  }
  std::cout << list.size() << " scenarios in " << data_file("config") << "; run one by name: doblab simulate NAME\n";
  return all_load ? 0 : 1;
}

}  // namespace doblab::cli
