// `doblab export RUN_DIR --mcap FILE.mcap`: a recorded run as one MCAP file for Foxglove,
// PlotJuggler and every MCAP reader (core/rundir/mcap_export.hpp, docs/interop.md).
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/rundir/mcap_export.hpp"

namespace doblab::cli {

static const char* kExportHelp =
    "usage: doblab export RUN_DIR --mcap FILE.mcap\n"
    "\n"
    "Writes a run directory (doblab simulate or run) as one MCAP file: JSON messages with JSON\n"
    "Schema schemas on /doblab/plant, /doblab/controller (per joint /doblab/joint<i>/... for\n"
    "several axes), /doblab/timing, /doblab/events and /doblab/prediction; the run id, the\n"
    "resolved scenario and summary.json as metadata. Log time = t_k of trajectory.csv. Chunked,\n"
    "indexed, with a summary section (docs/interop.md). A missing or torn run exits 2 naming\n"
    "the file.\n";

int write_mcap(const std::string& dir, const std::string& mcap, const std::string& who) {
  try {
    const McapExportStats st = export_mcap(dir, mcap);
    std::cout << "  wrote " << mcap << " (" << st.samples << " samples, " << st.events << " events; docs/interop.md)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << who << ": the MCAP export failed: " << e.what() << "\n";
    return 1;
  }
}

int cmd_export(const Args& args) {
  std::optional<std::string> dir, mcap;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kExportHelp;
      return 0;
    }
    if (a == "--mcap") {
      if (i + 1 >= args.size() || args[i + 1].empty()) throw UsageError("--mcap needs a file name");
      mcap = args[++i];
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
  try {
    st = export_mcap(*dir, *mcap);
  } catch (const McapExportError& e) {
    throw UsageError(e.what());  // exit 2: the run directory is bad input
  }
  std::cout << "wrote " << *mcap << ": " << st.samples << " samples (" << st.axes << (st.axes > 1 ? " axes" : " axis")
            << "), " << st.events << " events\n";
  return 0;
}

}  // namespace doblab::cli
