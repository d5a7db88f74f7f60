// `doblab export RUN_DIR --mcap FILE.mcap`: a recorded run as one MCAP file for Foxglove,
// PlotJuggler and every MCAP reader (core/rundir/mcap_export.hpp, docs/interop.md).
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/scenario/config.hpp"
#include "dashboard/prediction.hpp"

namespace doblab::cli {

static const char* kExportHelp =
    "usage: doblab export RUN_DIR --mcap FILE.mcap [--compression none|zstd]\n"
    "\n"
    "Writes a run directory (doblab simulate or run) as one MCAP file: JSON messages with JSON\n"
    "Schema schemas on /doblab/plant, /doblab/controller (per joint /doblab/joint<i>/... for\n"
    "several axes), /doblab/timing, /doblab/events, /doblab/prediction and, for one axis with\n"
    "its scenario.resolved.yaml, /doblab/predicted (the linear model's response, every sample);\n"
    "the run id, the resolved scenario and summary.json as metadata. Log time = t_k of\n"
    "trajectory.csv. Chunked, indexed, with a summary section (docs/interop.md); --compression\n"
    "zstd compresses each chunk (default none). A missing or torn run exits 2 naming the file.\n";

McapExportStats export_run_mcap(const std::string& dir, const std::string& mcap, const std::string& compression,
                                std::string& note) {
  McapExportOptions o;
  o.compression = compression;
  const std::string resolved = dir + "/scenario.resolved.yaml";
  if (!std::filesystem::is_regular_file(resolved)) {
    note = "no /doblab/predicted: the run directory has no scenario.resolved.yaml";
  } else {
    try {
      const Scenario s = load_scenario(resolved);
      if (s.robot) {
        note = "no /doblab/predicted for a robot: each joint's verdict over the workspace is on /doblab/joint<i>/prediction";
      } else {
        o.predicted.push_back(dashboard::predicted_samples(s));
      }
    } catch (const std::exception& e) {
      note = std::string("no /doblab/predicted: ") + resolved + " did not load: " + e.what();
    }
  }
  return export_mcap(dir, mcap, o);
}

int write_mcap(const std::string& dir, const std::string& mcap, const std::string& who) {
  try {
    std::string note;
    const McapExportStats st = export_run_mcap(dir, mcap, "", note);
    std::cout << "  wrote " << mcap << " (" << st.samples << " samples, " << st.events << " events; docs/interop.md)\n";
    if (!note.empty()) std::cout << "  note: " << note << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << who << ": the MCAP export failed: " << e.what() << "\n";
    return 1;
  }
}

int cmd_export(const Args& args) {
  std::optional<std::string> dir, mcap;
  std::string compression;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kExportHelp;
      return 0;
    }
    if (a == "--mcap") {
      if (i + 1 >= args.size() || args[i + 1].empty()) throw UsageError("--mcap needs a file name");
      mcap = args[++i];
    } else if (a == "--compression") {
      const std::string v = i + 1 < args.size() ? args[++i] : "";
      if (v != "none" && v != "zstd") throw UsageError("--compression: expected none or zstd, got '" + v + "'");
      compression = v == "zstd" ? "zstd" : "";
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "' (see doblab export --help)");
    } else if (dir) {
      throw UsageError("one RUN_DIR (got '" + *dir + "' and '" + a + "')");
    } else {
      dir = a;
    }
  }
  if (!dir) throw UsageError("missing RUN_DIR (see doblab export --help)");
  if (!mcap) throw UsageError("missing --mcap FILE.mcap (the one format export writes so far)");
  McapExportStats st;
  std::string note;
  try {
    st = export_run_mcap(*dir, *mcap, compression, note);
  } catch (const McapExportError& e) {
    throw UsageError(e.what());  // exit 2: the run directory is bad input
  }
  std::cout << "wrote " << *mcap << ": " << st.samples << " samples (" << st.axes << (st.axes > 1 ? " axes" : " axis")
            << "), " << st.events << " events" << (st.predicted ? ", the predicted response" : "")
            << (compression.empty() ? "" : ", zstd chunks") << "\n";
  if (!note.empty()) std::cout << "note: " << note << "\n";
  return 0;
}

}  // namespace doblab::cli
