// network.security in the scenario (docs/design.md §10, docs/security.md): whether the nodes use DDS
// Security and where their PKI is (scripts/make-pki.sh makes one). The files of a node are found
// by its role in pki_dir: ca.cert.pem, governance.p7s, <role>.cert.pem, <role>.key.pem,
// <role>.permissions.p7s. Plain data and its YAML reader; the DDS side is transport/security.hpp.
//
//   network:
//     security: {enabled: true, pki_dir: pki}   # pki_dir: as given if it exists from the working
//                                               # directory, else beside the scenario file
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace doblab {

struct SecurityParams {
  bool enabled = false;
  std::string pki_dir;  // absolute after loading (required when enabled)
};

namespace config {
class MapReader;
}

// Reads network.security (m: that mapping, maybe absent); a bad key is a ConfigError naming
// file:line:key and what was expected.
void read_security(config::MapReader m, const std::string& config_dir, SecurityParams& p);

// As written in scenario.resolved.yaml (loads back to the same SecurityParams).
nlohmann::json security_json(const SecurityParams& p);

}  // namespace doblab
