// Session rules (docs/design.md §3): one run = one session, owned by the plant.
//   run id      random 64-bit (or given), printed as 16 hex digits
//   partition   "doblab.<run id>" for every loop and record topic of the run
//   canonical   the resolved scenario as sorted JSON with every key (defaults included); the
//               per-host keys (network.profile, output.dir, realtime.fifo*) are left out so
//               that hosts with their own profiles still agree
//   digest      FNV-1a 64 of the canonical text, 16 hex digits
//   peer tag    the participant user data "doblab/1;role=R;run=ID;digest=D" by which the nodes
//               of one session recognise each other at discovery
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

// Every resolved key of the scenario, nested as in the YAML file.
nlohmann::json resolved_scenario(const Scenario& s);
// resolved_scenario() without the per-host keys, dumped with sorted keys.
std::string canonical_text(const Scenario& s);
std::string digest_of(const std::string& text);  // FNV-1a 64, 16 hex digits

std::uint64_t new_run_id();  // from std::random_device; never 0
std::string run_id_text(std::uint64_t id);
std::optional<std::uint64_t> parse_run_id(const std::string& text);  // 1-16 hex digits, not 0
std::string partition_of(std::uint64_t run_id);

// The first key path (e.g. "controller.dob.bandwidth") at which two canonical texts differ,
// with both values; nullopt when equal.
struct Difference {
  std::string key;
  std::string ours;
  std::string theirs;
};
std::optional<Difference> first_difference(const std::string& ours, const std::string& theirs);

struct PeerTag {
  std::string role;  // plant | controller | monitor | launcher | tool
  std::uint64_t run_id = 0;
  std::string digest;
};
std::string encode_tag(const PeerTag& t);
std::optional<PeerTag> decode_tag(const std::string& text);  // nullopt: not a doblab tag

}  // namespace doblab::runtime
