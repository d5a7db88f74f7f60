#include "core/loop/controller_checkpoint.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace doblab {

namespace {
constexpr std::size_t kValues = 7;
}

std::vector<double> checkpoint_values(const ControllerState& s) {
  return {s.pd.e_prev,      s.pd.q_prev,         s.pd.started ? 1.0 : 0.0, s.dob.tau_hat,
          s.dob.v_prev,     s.dob.current_prev,  s.velocity.v_filtered};
}

std::optional<ControllerState> state_from_values(const std::vector<double>& v) {
  if (v.size() != kValues) return std::nullopt;
  for (double x : v) {
    if (!std::isfinite(x)) return std::nullopt;
  }
  if (v[2] != 0.0 && v[2] != 1.0) return std::nullopt;
  ControllerState s;
  s.pd.e_prev = v[0];
  s.pd.q_prev = v[1];
  s.pd.started = v[2] == 1.0;
  s.dob.tau_hat = v[3];
  s.dob.v_prev = v[4];
  s.dob.current_prev = v[5];
  s.velocity.v_filtered = v[6];
  return s;
}

std::string checkpoint_text(const ControllerCheckpoint& c) {
  nlohmann::json bits = nlohmann::json::array();
  for (double x : checkpoint_values(c.state)) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(x)));
    bits.push_back(buf);
  }
  return nlohmann::json{{"k", c.k}, {"state", bits}}.dump() + "\n";
}

ControllerCheckpoint checkpoint_from_text(const std::string& text, const std::string& shown) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  auto bad = [&](const std::string& why) { return std::runtime_error(shown + ": not a controller checkpoint (" + why + ")"); };
  if (!j.is_object() || !j.contains("k") || !j["k"].is_number_integer() || !j.contains("state") ||
      !j["state"].is_array()) {
    throw bad("expected {\"k\": integer, \"state\": [hex, ...]}");
  }
  std::vector<double> values;
  for (const auto& h : j["state"]) {
    if (!h.is_string() || h.get<std::string>().size() != 16) throw bad("state entries are 16 hex digits");
    const std::string s = h.get<std::string>();
    if (s.find_first_not_of("0123456789abcdef") != std::string::npos) throw bad("state entries are 16 hex digits");
    values.push_back(std::bit_cast<double>(static_cast<std::uint64_t>(std::stoull(s, nullptr, 16))));
  }
  const auto state = state_from_values(values);
  if (!state) throw bad("expected " + std::to_string(kValues) + " finite values");
  ControllerCheckpoint c;
  c.k = j["k"].get<std::int64_t>();
  if (c.k < 0) throw bad("k must be >= 0");
  c.state = *state;
  return c;
}

}  // namespace doblab
