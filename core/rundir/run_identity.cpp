#include "core/rundir/run_identity.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/base/json_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/scenario/session.hpp"
#include "core/base/version.hpp"

namespace doblab {

namespace {
void emit(YAML::Emitter& out, const nlohmann::json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      emit(out, *it);
    }
    out << YAML::EndMap;
  } else if (j.is_array()) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& e : j) emit(out, e);
    out << YAML::EndSeq;
  } else if (j.is_null()) {
    out << YAML::Null;
  } else if (j.is_boolean()) {
    out << j.get<bool>();
  } else if (j.is_number_integer()) {
    out << j.get<std::int64_t>();
  } else if (j.is_number_unsigned()) {
    out << j.get<std::uint64_t>();
  } else if (j.is_number_float()) {
    out << j.get<double>();
  } else {
    out << YAML::DoubleQuoted << j.get<std::string>();
  }
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << text;
  if (f) f.flush();
  if (!f) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}
}  // namespace

std::string resolved_yaml(const Scenario& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  emit(out, runtime::resolved_scenario(s));
  return std::string(out.c_str()) + "\n";
}

void write_run_identity(const std::string& dir, const Scenario& s, const std::string& run_id, const std::string& digest,
                        const std::string& command) {
  write_file(dir + "/scenario.resolved.yaml", "# resolved by doblab " + std::string(version()) + "\n" + resolved_yaml(s));
  const nlohmann::json j{{"command", command},
                         {"run_id", run_id.empty() ? nlohmann::json(nullptr) : nlohmann::json(run_id)},
                         {"scenario_digest", digest},
                         {"version", version()},
                         {"source_file", s.source_file}};
  write_file(dir + "/run.json", j.dump(2) + "\n");
}

namespace {
// What a run writes into its directory (besides the lock, which the kernel releases).
bool is_run_file(const std::string& name) {
  static const char* kFiles[] = {"trajectory.csv", "trajectory.columns.json", "timing.csv", "timing.columns.json",
                                 "summary.json", "events.jsonl", "scenario.resolved.yaml", "run.json",
                                 "plant.log", "controller.log", "standby.log", "monitor.log"};
  for (const char* f : kFiles) {
    if (name == f) return true;
  }
  const bool restart_log = name.find("-restart-") != std::string::npos && name.size() > 4 &&
                           name.compare(name.size() - 4, 4, ".log") == 0;
  const bool temporary = name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos;  // atomic_file.hpp
  return restart_log || temporary;
}
}  // namespace

namespace {
std::string text_of(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// The run id of events.jsonl's `mode` event (among its first lines), "" when there is none.
std::string events_run_id(const std::string& path) {
  LineReader in(path, 65536);
  if (!in.is_open()) return "";
  std::string_view line;
  for (int n = 0; n < 64 && in.next(line) == LineReader::Status::line; ++n) {
    if (line.find("\"mode\"") == std::string_view::npos) continue;
    const nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
    if (text_of(e, "kind") == "mode") return text_of(e.value("detail", nlohmann::json()), "run_id");
  }
  return "";
}
}  // namespace

std::optional<std::string> mixed_run_files(const std::string& dir) {
  const nlohmann::json id = read_json_object_file(dir + "/run.json").value;  // bounded; null when absent or bad
  if (!id.is_object()) return std::nullopt;
  const nlohmann::json sum = read_json_object_file(dir + "/summary.json").value;
  for (const char* key : {"run_id", "scenario_digest"}) {
    const std::string a = text_of(id, key), b = text_of(sum, key);
    if (!a.empty() && !b.empty() && a != b) {
      return dir + ": summary.json is of " + key + " " + b + ", run.json of " + a + ": files of different runs";
    }
  }
  const std::string run = text_of(id, "run_id"), events = events_run_id(dir + "/events.jsonl");
  if (!run.empty() && !events.empty() && run != events) {
    return dir + ": events.jsonl is of run_id " + events + ", run.json of " + run + ": files of different runs";
  }
  return std::nullopt;
}

std::optional<std::string> finished_run_in(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(dir + "/summary.json", ec)) return std::nullopt;
  std::string what = "a finished run";
  const nlohmann::json id = read_json_object_file(dir + "/run.json").value;
  if (id.is_object()) {
    const std::string command = id.value("command", std::string("doblab"));
    const nlohmann::json run = id.value("run_id", nlohmann::json());
    what = "a finished run (doblab " + command + ") of " + id.value("source_file", std::string("?")) +
           (run.is_string() ? ", run id " + run.get<std::string>() : "");
  }
  return dir + " holds " + what + ": choose another --out, or --force to clear doblab's files in it first";
}

std::size_t clear_run_files(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::size_t removed = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec) || !is_run_file(e.path().filename().string())) continue;
    if (fs::remove(e.path(), ec)) ++removed;
    if (ec) throw std::runtime_error("cannot remove " + e.path().string() + ": " + ec.message());
  }
  return removed;
}

}  // namespace doblab
