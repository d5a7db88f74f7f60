#include "core/scenario/security_config.hpp"

#include <filesystem>

// GCC 12 reports a false -Wrestrict inside std::string's operator+ once config_reader.hpp's
// Source::where is inlined here (GCC bug 105329); nothing in this file copies overlapping memory.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include "core/scenario/config_reader.hpp"

namespace doblab {

void read_security(config::MapReader m, const std::string& config_dir, SecurityParams& p) {
  p.enabled = m.boolean("enabled", false);
  const bool given = m.has_non_null("pki_dir");
  if (p.enabled && !given) {
    if (!m.has("pki_dir")) m.missing("pki_dir", "the directory made by scripts/make-pki.sh, since enabled is true");
    m.fail("pki_dir", "the directory made by scripts/make-pki.sh, since enabled is true");
  }
  if (given) {
    const std::string text = m.string("pki_dir", std::nullopt);
    namespace fs = std::filesystem;
    // Like network.profile: as given (from the working directory), else beside the scenario file.
    fs::path dir(text);
    std::error_code ec;
    if (dir.is_relative() && !fs::exists(dir, ec) && fs::exists(fs::path(config_dir) / dir, ec)) {
      dir = fs::path(config_dir) / dir;
    }
    // Checked only when used: `--set network.security.enabled=false` must not need the PKI.
    if (p.enabled) {
      if (!fs::exists(dir, ec)) m.fail("pki_dir", "the directory made by scripts/make-pki.sh", "no such directory");
      if (!fs::is_directory(dir, ec)) m.fail("pki_dir", "the directory made by scripts/make-pki.sh", "not a directory");
    }
    p.pki_dir = fs::absolute(dir, ec).lexically_normal().string();
    if (ec) p.pki_dir = dir.string();
  }
  m.finish();
}

nlohmann::json security_json(const SecurityParams& p) {
  return nlohmann::json{{"enabled", p.enabled}, {"pki_dir", p.pki_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.pki_dir)}};
}

}  // namespace doblab
