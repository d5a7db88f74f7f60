// DDS Security for one participant (docs/design.md §10, docs/security.md): the builtin plugins of
// Fast DDS 2.9 — PKI-DH authentication, Access-Permissions (signed governance and per-role
// permissions), AES-GCM-GMAC crypto — loaded from the files of network.security.pki_dir that
// belong to the participant's role (scripts/make-pki.sh names them so).
//
// The files are checked here, up front, with the OpenSSL C API, so that a bad PKI is one clear
// message naming the file (exit 2) rather than a participant that Fast DDS refuses with a log
// line, or one that silently finds no peer: every file exists and is readable; the CA and the
// node certificate parse and are valid now; the node certificate is signed by the CA; the private
// key is the certificate's; governance and permissions are S/MIME documents signed by the CA;
// the permissions grant the certificate's subject (compared as Fast DDS does: the RFC 2253 text).
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <optional>
#include <string>

#include "core/scenario/security_config.hpp"

namespace doblab::transport {

// One participant's files, absolute paths.
struct Credentials {
  std::string role;         // plant | controller | monitor | launcher
  std::string ca;           // ca.cert.pem: identity CA and permissions CA
  std::string certificate;  // <role>.cert.pem
  std::string private_key;  // <role>.key.pem
  std::string governance;   // governance.p7s
  std::string permissions;  // <role>.permissions.p7s
  std::string subject;      // the certificate's subject, RFC 2253 (filled by check_credentials)
};

// The files of `role` in p.pki_dir, checked (throws SecurityError naming the file); nullopt when
// security is off. With `domain`, the subject's grant must also allow something on it.
std::optional<Credentials> credentials(const SecurityParams& p, const std::string& role,
                                       std::optional<int> domain = std::nullopt);
Credentials credential_files(const std::string& pki_dir, const std::string& role);  // unchecked
void check_credentials(Credentials& c, std::optional<int> domain = std::nullopt);

// The Fast DDS properties (dds.sec.*) of the three builtin plugins, file:// URIs.
void add_security_properties(eprosima::fastdds::dds::DomainParticipantQos& qos, const Credentials& c);

}  // namespace doblab::transport
