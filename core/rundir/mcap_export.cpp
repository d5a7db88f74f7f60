#include "core/rundir/mcap_export.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/base/json_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/base/regular_file.hpp"
#include "core/base/version.hpp"
#include "core/rundir/columns.hpp"
#include "core/rundir/mcap_writer.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/rundir/run_output.hpp"

namespace doblab {

namespace {

using nlohmann::json;
constexpr std::size_t kMaxEventLine = 1024 * 1024;

// JSON Schema of an object of numbers (integers where named).
std::string schema(const std::vector<const char*>& numbers, const std::vector<const char*>& integers) {
  json props = json::object();
  for (const char* n : integers) props[n] = {{"type", "integer"}};
  for (const char* n : numbers) props[n] = {{"type", "number"}};
  return json{{"type", "object"}, {"properties", props}}.dump();
}

// "key":v, with the shortest text that reads back as the same double (std::to_chars).
void num(std::string& out, const char* key, double v) {
  out += '"';
  out += key;
  out += "\":";
  if (std::isfinite(v)) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  } else {
    out += "null";
  }
  out += ',';
}

// {"k":…, the fields…}: `out` is reused from message to message (no allocation per sample).
void open_object(std::string& out, std::int64_t k) {
  out.assign("{\"");
  out += column::k;
  out += "\":";
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, k);
  out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  out += ',';
}

void close_object(std::string& out) { out.back() = '}'; }  // over the last comma

// The fields of a sample's two messages: the schema and the message are made from one table.
struct Field {
  const char* name;
  double TrajectoryRow::*member;
};
constexpr Field kPlantFields[] = {{column::t, &TrajectoryRow::t},           {column::q, &TrajectoryRow::q},
                                  {column::qdot, &TrajectoryRow::qdot},     {column::q_meas, &TrajectoryRow::q_meas},
                                  {column::v_meas, &TrajectoryRow::v_meas}, {column::current_applied, &TrajectoryRow::current_applied},
                                  {column::tau_dis, &TrajectoryRow::tau_dis}};
constexpr Field kControllerFields[] = {{column::t, &TrajectoryRow::t},
                                       {column::q_ref, &TrajectoryRow::q_ref},
                                       {column::current, &TrajectoryRow::current},
                                       {column::tau_dis_hat, &TrajectoryRow::tau_dis_hat},
                                       {column::qdd_des, &TrajectoryRow::qdd_des}};

template <std::size_t N>
void sample_message(std::string& f, const TrajectoryRow& r, const Field (&fields)[N]) {
  open_object(f, r.k);
  for (const Field& x : fields) num(f, x.name, r.*x.member);
  close_object(f);
}

template <std::size_t N>
std::vector<const char*> names(const Field (&fields)[N]) {
  std::vector<const char*> out;
  for (const Field& x : fields) out.push_back(x.name);
  return out;
}

std::string timing_message(const TimingRow& r) {
  std::string f;
  open_object(f, r.k);
  num(f, column::t, r.t);
  num(f, column::command_latency_us, r.command_latency_us);
  num(f, column::plant_period_error_us, r.plant_period_error_us);
  num(f, column::controller_period_error_us, r.controller_period_error_us);
  num(f, column::compute_us, r.compute_us);
  for (const auto& [name, flag] : {std::pair{column::deadline_miss, r.deadline_miss}, std::pair{column::watchdog, r.watchdog},
                                   std::pair{column::late, r.late}, std::pair{column::controller_sample, r.has_controller}}) {
    f += '"';
    f += name;
    f += flag ? "\":1," : "\":0,";
  }
  close_object(f);
  return f;
}

std::uint64_t ns_of(double t) { return t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0; }

// scenario.resolved.yaml, bounded (a scenario is at most 1 MiB; the resolved form a few times that).
std::string resolved_text(const std::string& path) {
  FileText f = read_regular_file(path, 16u << 20);
  if (f.error) throw McapExportError(path + ": " + *f.error);
  return std::move(f.text);
}

struct Channels {
  std::vector<std::uint16_t> plant, controller, prediction, predicted;
  std::uint16_t timing = 0, events = 0;
};

std::string predicted_schema() {
  return json{{"type", "object"},
              {"title", "the linear model's predicted response (docs/interop.md)"},
              {"properties",
               {{"k", {{"type", "integer"}}}, {"t", {{"type", "number"}}}, {"q", {{"type", {"number", "null"}}}},
                {"q_ref", {{"type", "number"}}}}},
              {"required", {"k", "t", "q", "q_ref"}}}
      .dump();
}

void add_predicted(McapWriter& w, const std::vector<std::uint16_t>& channels,
                   const std::vector<std::vector<PredictedSample>>& predicted, McapExportStats& stats) {
  std::string text;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    for (std::size_t k = 0; k < predicted[i].size(); ++k) {
      const PredictedSample& p = predicted[i][k];
      open_object(text, static_cast<std::int64_t>(k));
      num(text, "t", p.t);
      num(text, "q", p.q);  // null when the prediction diverged
      num(text, "q_ref", p.q_ref);
      close_object(text);
      w.message(channels[i], ns_of(p.t), text);
      ++stats.predicted;
    }
  }
}

Channels declare(McapWriter& w, std::size_t axes, bool timing, bool predicted) {
  const std::uint16_t plant = w.add_schema("doblab.Plant", "jsonschema", plant_schema());
  const std::uint16_t ctl = w.add_schema("doblab.Controller", "jsonschema", controller_schema());
  const std::uint16_t pred = w.add_schema("doblab.Prediction", "jsonschema", json{{"type", "object"}}.dump());
  const std::uint16_t event = w.add_schema("doblab.Event", "jsonschema", json{{"type", "object"}}.dump());
  const std::uint16_t response = predicted ? w.add_schema("doblab.Predicted", "jsonschema", predicted_schema()) : 0;
  Channels c;
  for (std::size_t i = 0; i < axes; ++i) {
    const std::string prefix = channel_prefix(i, axes);
    c.plant.push_back(w.add_channel(plant, prefix + "plant", "json"));
    c.controller.push_back(w.add_channel(ctl, prefix + "controller", "json"));
    c.prediction.push_back(w.add_channel(pred, prefix + "prediction", "json"));
    if (predicted) c.predicted.push_back(w.add_channel(response, prefix + "predicted", "json"));
  }
  if (timing) {
    const std::uint16_t t = w.add_schema(
        "doblab.Timing", "jsonschema",
        schema({column::t, column::command_latency_us, column::plant_period_error_us, column::controller_period_error_us,
                column::compute_us},
               {column::k, column::deadline_miss, column::watchdog, column::late, column::controller_sample}));
    c.timing = w.add_channel(t, "/doblab/timing", "json");
  }
  c.events = w.add_channel(event, "/doblab/events", "json");
  return c;
}

json read_summary(const std::string& dir) {
  const std::string path = dir + "/summary.json";
  if (!std::filesystem::is_regular_file(path)) throw McapExportError(path + ": missing (not a finished doblab run)");
  JsonFile f = read_json_object_file(path);
  if (f.error) throw McapExportError(path + ": " + *f.error);
  return f.value;
}

void add_predictions(McapWriter& w, const Channels& c, const json& summary) {
  const json& axes = summary.contains("axes") && summary["axes"].is_array() ? summary["axes"] : json::array({summary});
  for (std::size_t i = 0; i < c.prediction.size() && i < axes.size(); ++i) {
    const json& a = axes[i];
    json p{{"predicted", a.value("predicted", json())}, {"verdict", a.value("verdict", json())},
           {"predicted_segments", a.value("predicted_segments", json())}};
    if (a.contains("workspace")) p["workspace"] = a["workspace"];
    w.message(c.prediction[i], 0, p.dump());
  }
}

std::int64_t add_events(McapWriter& w, std::uint16_t channel, const std::string& path, double ts) {
  if (!std::filesystem::exists(path)) return 0;
  LineReader in(path, kMaxEventLine);
  if (!in.is_open()) throw McapExportError(path + ": cannot be read");
  std::int64_t n = 0;
  std::string_view line;
  for (auto st = in.next(line); st != LineReader::Status::end; st = in.next(line)) {
    const std::string where = path + ":" + std::to_string(in.number());
    if (st == LineReader::Status::torn) throw McapExportError(where + ": a torn last line (the writer was cut short)");
    if (st == LineReader::Status::too_long) throw McapExportError(where + ": a line over 1 MiB (not doblab's events)");
    if (line.empty()) continue;
    json e = json::parse(line, nullptr, false);
    if (e.is_discarded() || !e.is_object()) throw McapExportError(where + ": not a JSON object");
    const double k = e.contains("k") && e["k"].is_number() ? e["k"].get<double>() : 0.0;
    w.message(channel, ns_of(k * ts), std::string(line));  // the line as the node wrote it
    ++n;
  }
  return n;
}

void add_timing(McapWriter& w, std::uint16_t channel, const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  if (line != timing_csv_header()) throw McapExportError(path + ":1: unexpected header");
  for (std::int64_t n = 2; std::getline(in, line); ++n) {
    TimingRow r;
    if (!parse_timing_line(line, r)) throw McapExportError(path + ":" + std::to_string(n) + ": malformed row");
    w.message(channel, ns_of(r.t), timing_message(r));
  }
}

std::map<std::string, std::string> flat(const json& j) {
  std::map<std::string, std::string> m;
  for (auto it = j.begin(); it != j.end(); ++it) m[it.key()] = it->is_string() ? it->get<std::string>() : it->dump();
  return m;
}

}  // namespace

std::string channel_prefix(std::size_t axis, std::size_t axes) {
  return axes <= 1 ? "/doblab/" : "/doblab/joint" + std::to_string(axis) + "/";
}
std::string plant_schema() { return schema(names(kPlantFields), {column::k}); }
std::string controller_schema() { return schema(names(kControllerFields), {column::k}); }
void plant_message(std::string& out, const TrajectoryRow& r) { sample_message(out, r, kPlantFields); }
void controller_message(std::string& out, const TrajectoryRow& r) { sample_message(out, r, kControllerFields); }

McapExportStats export_mcap(const std::string& dir, const std::string& mcap_path, const McapExportOptions& o) {
  if (!std::filesystem::is_directory(dir)) throw McapExportError(dir + ": not a directory");
  const std::string traj = dir + "/trajectory.csv";
  if (!std::filesystem::is_regular_file(traj)) throw McapExportError(traj + ": missing (not a doblab run directory)");
  if (const auto mixed = mixed_run_files(dir)) throw McapExportError(*mixed);
  const json summary = read_summary(dir);
  const double ts = summary.value("scenario", json::object()).value("sample_time", 0.0);
  if (!(ts > 0.0)) throw McapExportError(dir + "/summary.json: no scenario.sample_time");
  McapExportStats stats;
  stats.axes = summary.contains("axes") && summary["axes"].is_array() ? summary["axes"].size() : 1;
  const bool timing = std::filesystem::is_regular_file(dir + "/timing.csv");
  if (!o.predicted.empty() && o.predicted.size() != stats.axes) {
    throw McapExportError(dir + ": a predicted response for " + std::to_string(o.predicted.size()) + " joints, the run has " +
                          std::to_string(stats.axes));
  }
  McapWriter w(mcap_path, "", std::string("doblab ") + version(), o.compression);
  const Channels c = declare(w, stats.axes, timing, !o.predicted.empty());
  add_predictions(w, c, summary);
  add_predicted(w, c.predicted, o.predicted, stats);
  try {
    std::string text;
    for_each_axis_row(traj, [&](std::size_t axis, const TrajectoryRow& r) {
      if (axis >= stats.axes) throw McapExportError(traj + ": axis " + std::to_string(axis) + " beyond summary.json's axes");
      const std::uint64_t t = ns_of(r.t);
      plant_message(text, r);
      w.message(c.plant[axis], t, text);
      controller_message(text, r);
      w.message(c.controller[axis], t, text);
      ++stats.samples;
    });
  } catch (const McapExportError&) {
    throw;
  } catch (const std::exception& e) {
    throw McapExportError(e.what());
  }
  if (timing) add_timing(w, c.timing, dir + "/timing.csv");
  stats.events = add_events(w, c.events, dir + "/events.jsonl", ts);
  if (const JsonFile run = read_json_object_file(dir + "/run.json"); !run.error) w.metadata("doblab.run", flat(run.value));
  if (std::filesystem::is_regular_file(dir + "/scenario.resolved.yaml")) {
    w.metadata("doblab.scenario", {{"resolved_yaml", resolved_text(dir + "/scenario.resolved.yaml")}});
  }
  w.metadata("doblab.summary", {{"json", summary.dump()}});
  w.finish();
  stats.messages = 2 * stats.samples + stats.events + stats.predicted;
  return stats;
}

}  // namespace doblab
