// libFuzzer target: the readers of a run directory on hostile files. The input is cut at each
// "\n@@@\n" into trajectory.csv, timing.csv, events.jsonl and summary.json of a scratch
// directory, which is then read by the dashboard's run reader (dashboard and plot), the
// trajectory reader of analyze --measured, analyze --latency-from and the bounded JSON reader.
// Each may refuse (its exceptions name the file); none may crash, hang or touch memory it does
// not own (ASan + UBSan), and what the dashboard reader accepts has its samples in k order, k ≥ 0.
#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/study/measured_latency.hpp"
#include "core/base/json_file.hpp"
#include "core/rundir/run_output.hpp"
#include "dashboard/run_reader.hpp"

namespace {

const std::string& scratch() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/doblab-fuzz-run-dir-XXXXXX";
    if (!mkdtemp(tmpl)) __builtin_trap();
    return std::string(tmpl);
  }();
  return dir;
}

void write_parts(std::string_view input) {
  static const char* const kFiles[] = {"trajectory.csv", "timing.csv", "events.jsonl", "summary.json"};
  const std::string_view cut = "\n@@@\n";
  for (const char* name : kFiles) {
    const std::size_t at = input.find(cut);
    const std::string_view part = input.substr(0, at);
    std::ofstream(scratch() + "/" + name, std::ios::binary | std::ios::trunc).write(part.data(), static_cast<std::streamsize>(part.size()));
    input = at == std::string_view::npos ? std::string_view() : input.substr(at + cut.size());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  write_parts(std::string_view(reinterpret_cast<const char*>(data), size));
  const std::string& dir = scratch();
  try {
    const doblab::dashboard::RunDirectory r = doblab::dashboard::read_run_directory(dir);
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      if (r.points[i].k < 0 || (i > 0 && r.points[i].k < r.points[i - 1].k)) __builtin_trap();
    }
  } catch (const std::exception&) {
  }
  try {
    doblab::for_each_trajectory_row(dir + "/trajectory.csv", [](const doblab::TrajectoryRow&) {});
  } catch (const std::runtime_error&) {
  }
  try {
    doblab::analysis::measured_latency(dir);
  } catch (const std::exception&) {
  }
  const doblab::JsonFile j = doblab::read_json_object_file(dir + "/summary.json");
  if (!j.error && !j.value.is_object()) __builtin_trap();
  return 0;
}
