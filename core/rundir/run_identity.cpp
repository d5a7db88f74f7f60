#include "core/rundir/run_identity.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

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

}  // namespace doblab
