#include "transport/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>

#include "transport/participant.hpp"

namespace doblab::transport {

namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;

// The newest OpenSSL error as text (and the queue cleared).
std::string ssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

void check_readable(const std::string& path, const char* what) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) {
    throw SecurityError(std::string(what) + " " + path + ": no such file (scripts/make-pki.sh makes it)");
  }
  if (!std::filesystem::is_regular_file(st)) throw SecurityError(std::string(what) + " " + path + ": not a regular file");
  if (::access(path.c_str(), R_OK) != 0) throw SecurityError(std::string(what) + " " + path + ": not readable");
}

Bio open_file(const std::string& path, const char* what) {
  check_readable(path, what);
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) throw SecurityError(std::string(what) + " " + path + ": cannot open (" + ssl_error() + ")");
  return b;
}

Cert read_cert(const std::string& path, const char* what) {
  Bio b = open_file(path, what);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) throw SecurityError(std::string(what) + " " + path + ": not a PEM X.509 certificate (" + ssl_error() + ")");
  return c;
}

std::string time_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string subject_text(X509* c) {  // as `openssl x509 -subject -nameopt RFC2253`
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

void check_dates(X509* c, const std::string& path, const char* what) {
  if (X509_cmp_current_time(X509_get0_notAfter(c)) < 0) {
    throw SecurityError(std::string(what) + " " + path + ": expired on " + time_text(X509_get0_notAfter(c)));
  }
  if (X509_cmp_current_time(X509_get0_notBefore(c)) > 0) {
    throw SecurityError(std::string(what) + " " + path + ": not valid before " + time_text(X509_get0_notBefore(c)));
  }
}

// Content of an S/MIME document signed by a certificate of `store` (as Fast DDS reads it).
std::string verified_content(const std::string& path, const char* what, X509_STORE* store, const std::string& ca) {
  Bio in = open_file(path, what);
  BIO* indata = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &indata));
  Bio content(indata);
  if (!p7) throw SecurityError(std::string(what) + " " + path + ": not an S/MIME signed document (" + ssl_error() + ")");
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, content.get(), out.get(), PKCS7_TEXT) != 1) {
    throw SecurityError(std::string(what) + " " + path + ": signature does not verify against the CA " + ca + " (" +
                        ssl_error() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

std::string uri(const std::string& path) { return "file://" + path; }

}  // namespace

Credentials credential_files(const std::string& pki_dir, const std::string& role) {
  const std::filesystem::path d = std::filesystem::absolute(pki_dir);
  Credentials c;
  c.role = role;
  c.ca = (d / "ca.cert.pem").string();
  c.certificate = (d / (role + ".cert.pem")).string();
  c.private_key = (d / (role + ".key.pem")).string();
  c.governance = (d / "governance.p7s").string();
  c.permissions = (d / (role + ".permissions.p7s")).string();
  return c;
}

std::optional<Credentials> credentials(const SecurityParams& p, const std::string& role, std::optional<int> domain) {
  if (!p.enabled) return std::nullopt;
  Credentials c = credential_files(p.pki_dir, role);
  check_credentials(c, domain);
  return c;
}

namespace {

// The text between <tag> and </tag> from `from`, and where it ends; nullopt when none.
std::optional<std::pair<std::string, std::size_t>> element(const std::string& xml, const std::string& tag,
                                                           std::size_t from, std::size_t until) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const std::size_t a = xml.find(open, from);
  if (a == std::string::npos || a >= until) return std::nullopt;
  const std::size_t b = xml.find(close, a + open.size());
  if (b == std::string::npos || b > until) return std::nullopt;
  return std::make_pair(xml.substr(a + open.size(), b - a - open.size()), b + close.size());
}

// Does a <domains> block (DDS Security permissions: <id>N</id>, <id_range><min>a</min>
// [<max>b</max>]</id_range>) name `domain`?
bool domains_cover(const std::string& block, long domain) {
  const auto number = [](const std::string& t) { return std::atol(trim(t).c_str()); };
  for (auto e = element(block, "id", 0, block.size()); e; e = element(block, "id", e->second, block.size())) {
    if (number(e->first) == domain) return true;
  }
  for (auto r = element(block, "id_range", 0, block.size()); r; r = element(block, "id_range", r->second, block.size())) {
    const auto lo = element(r->first, "min", 0, r->first.size());
    const auto hi = element(r->first, "max", 0, r->first.size());  // none: no upper end
    if (domain >= (lo ? number(lo->first) : 0) && (!hi || domain <= number(hi->first))) return true;
  }
  return false;
}

// Does the grant holding the subject at `subject_at` allow anything on `domain`?
bool grant_allows_domain(const std::string& perms, std::size_t subject_at, long domain) {
  const std::size_t begin = perms.rfind("<grant", subject_at);
  const std::size_t end = perms.find("</grant>", subject_at);
  if (begin == std::string::npos || end == std::string::npos) return false;
  for (auto rule = element(perms, "allow_rule", begin, end); rule; rule = element(perms, "allow_rule", rule->second, end)) {
    if (const auto d = element(rule->first, "domains", 0, rule->first.size()); d && domains_cover(d->first, domain)) return true;
  }
  return false;
}

}  // namespace

void check_credentials(Credentials& c, std::optional<int> domain) {
  ERR_clear_error();
  const Cert ca = read_cert(c.ca, "CA certificate");
  check_dates(ca.get(), c.ca, "CA certificate");
  const Cert cert = read_cert(c.certificate, "certificate");
  check_dates(cert.get(), c.certificate, "certificate");
  EVP_PKEY* ca_key = X509_get0_pubkey(ca.get());
  if (X509_check_issued(ca.get(), cert.get()) != X509_V_OK || !ca_key || X509_verify(cert.get(), ca_key) != 1) {
    ERR_clear_error();
    throw SecurityError("certificate " + c.certificate + ": not signed by the CA " + c.ca + " (its issuer: " +
                        [&] {
                          Bio b(BIO_new(BIO_s_mem()));
                          X509_NAME_print_ex(b.get(), X509_get_issuer_name(cert.get()), 0, XN_FLAG_RFC2253);
                          char* data = nullptr;
                          const long n = BIO_get_mem_data(b.get(), &data);
                          return std::string(data, static_cast<std::size_t>(n));
                        }() +
                        ")");
  }
  {
    Bio b = open_file(c.private_key, "private key");
    // No passphrase prompt: an encrypted key is an error, not a question on the terminal.
    Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, [](char*, int, int, void*) { return 0; }, nullptr));
    if (!key) throw SecurityError("private key " + c.private_key + ": not an unencrypted PEM private key (" + ssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      throw SecurityError("private key " + c.private_key + ": does not belong to the certificate " + c.certificate);
    }
  }
  c.subject = subject_text(cert.get());
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    throw SecurityError("CA certificate " + c.ca + ": cannot be used (" + ssl_error() + ")");
  }
  verified_content(c.governance, "governance", store.get(), c.ca);
  const std::string perms = verified_content(c.permissions, "permissions", store.get(), c.ca);
  // Fast DDS finds the grant by the subject's RFC 2253 text: look for it the same way.
  bool granted = false;
  std::size_t grant_at = 0;
  for (std::size_t at = perms.find("<subject_name>"); at != std::string::npos && !granted;
       at = perms.find("<subject_name>", at + 1)) {
    const std::size_t from = at + std::string("<subject_name>").size();
    const std::size_t to = perms.find("</subject_name>", from);
    if (to == std::string::npos) break;
    granted = trim(perms.substr(from, to - from)) == c.subject;
    grant_at = at;
  }
  if (!granted) {
    throw SecurityError("permissions " + c.permissions + ": no grant for '" + c.subject + "', the subject of " +
                        c.certificate + " (subject names must equal `openssl x509 -noout -subject -nameopt RFC2253`)");
  }
  // Fast DDS would only refuse to match, silently: a grant without the run's domain is named here.
  if (domain && !grant_allows_domain(perms, grant_at, *domain)) {
    throw SecurityError("permissions " + c.permissions + ": the grant for '" + c.subject + "' allows nothing on domain " +
                        std::to_string(*domain) + " (no allow_rule whose <domains> name it)");
  }
}

void add_security_properties(eprosima::fastdds::dds::DomainParticipantQos& qos, const Credentials& c) {
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(c.ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(c.certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(c.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(c.ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(c.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(c.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace doblab::transport
