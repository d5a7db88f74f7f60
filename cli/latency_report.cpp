#include "cli/latency_report.hpp"

#include "core/base/json_file.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "core/study/measured_latency.hpp"
#include "core/rundir/run_output.hpp"

namespace doblab::cli {

namespace {

std::string num(const nlohmann::json& v, const char* format = "%.6g") {
  if (!v.is_number()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, format, v.get<double>());
  return b;
}

std::string verdict(const nlohmann::json& p) {
  if (p.contains("error")) return p["error"].get<std::string>();
  return "max|p| = " + num(p["max_pole_modulus"], "%.10g") + ", ln max|p| = " + num(p["growth_rate_per_sample"], "%.4g") +
         "/sample, zeta = " + num(p["zeta"], "%.3g") + ", " + (p["stable"].get<bool>() ? "stable" : "UNSTABLE");
}

}  // namespace

std::string latency_report(const nlohmann::json& j) {
  const auto& r = j["run_samples"];
  std::string t = "latency from " + j["run_dir"].get<std::string>() + " (" + j["mode"].get<std::string>() + ", " +
                  std::to_string(j["samples_with_latency"].get<long long>()) + " samples): " +
                  j["source"].get<std::string>() + "\n";
  t += "  mean " + num(r["mean"]) + " samples (" + num(j["mean_us"], "%.4g") + " us)  p50 " + num(r["p50"]) + "  p90 " +
       num(r["p90"]) + "  p99 " + num(r["p99"]) + "  min " + num(r["min"]) + "  max " + num(r["max"]) +
       "  (samples of T_s = " + num(j["run_sample_time"], "%g") + " s)\n";
  t += "  loop delay of the prediction: the mean, " + num(j["loop_delay_samples"], "%.10g") +
       " samples (replacing the config's network delays, " + num(j["replaced_delay_samples"]) + ")\n";
  t += "  at the mean: " + verdict(j["prediction"]) + "\n";
  t += "  at the p99 (" + num(j["p99_prediction"]["loop_delay_samples"]) + " samples): " + verdict(j["p99_prediction"]) +
       "\n";
  return t + "\n";
}

void report_measured_latency_prediction(const Scenario& s, const std::string& dir, std::ostream& out) {
  analysis::MeasuredLatency m;
  try {
    m = analysis::measured_latency(dir);
  } catch (const std::invalid_argument& e) {
    out << "  prediction with measured latency: n/a (" << e.what() << ")\n";
    return;
  }
  nlohmann::json j = analysis::latency_prediction_json(m, s);
  const std::string path = dir + "/summary.json";
  JsonFile f = read_json_object_file(path);
  if (f.error) return;
  nlohmann::json& summary = f.value;
  const nlohmann::json observed = summary["observed"].is_object() ? summary["observed"] : nlohmann::json::object();
  j["observed"] = {{"growth_rate_per_sample", observed.value("growth_rate_per_sample", nlohmann::json(nullptr))},
                   {"classification", json_field(observed, "classification", std::string("unknown"), path)},
                   {"overshoot_pct", summary.value("overshoot_pct", nlohmann::json(nullptr))}};
  const std::string predicted = j["prediction"].value("classification", std::string("n/a"));
  // The run is judged against the loop it really had; the configured verdict stays beside it.
  nlohmann::json v = verdict_json("measured loop delay", predicted, j["observed"]["classification"].get<std::string>());
  j["agree"] = v["agrees"];
  summary["prediction_measured_latency"] = j;
  v["loop_delay_samples"] = j["loop_delay_samples"];
  v["configured"] = summary["verdict"].is_object() ? summary["verdict"] : nlohmann::json(nullptr);
  summary["verdict"] = v;
  write_json(path, summary);
  out << "  prediction with the measured latency (mean " << num(j["run_samples"]["mean"]) << " samples = "
      << num(j["mean_us"], "%.4g") << " us, p99 " << num(j["run_samples"]["p99"]) << "): " << verdict(j["prediction"])
      << "\n    at the p99 delay: " << verdict(j["p99_prediction"]) << "\n    observed: "
      << j["observed"]["classification"].get<std::string>() << ", growth "
      << num(j["observed"]["growth_rate_per_sample"], "%.4g") << "/sample, overshoot "
      << num(j["observed"]["overshoot_pct"], "%.4g") << " %  (predicted " << predicted
      << (j["agree"].get<bool>() ? ", agrees" : ", DISAGREES") << ")\n";
  const auto& cfg = summary["verdict"]["configured"];
  if (cfg.is_object()) {
    out << "  verdict: judged against the measured loop delay " << num(j["loop_delay_samples"], "%.4g") << " samples ("
        << (j["agree"].get<bool>() ? "agrees" : "DISAGREES") << "); at the configured delay the prediction is "
        << cfg.value("predicted", std::string("n/a")) << " ("
        << (cfg.value("agrees", false) ? "agrees" : "disagrees") << ")\n";
  }
}

}  // namespace doblab::cli
