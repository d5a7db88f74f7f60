// network.security (core/scenario/security_config.hpp): defaults, the strict reader's messages, pki_dir
// resolved beside the scenario file, and the resolved text that loads back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/scenario/config.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/scenario/session.hpp"
#include "tests/unit/test_config_error.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::string& path, const std::vector<std::string>& overrides) {
  return test::config_error_of([&] { load_scenario(path, overrides); }, path);
}

// The Fig. 6 scenario in `dir` with a network.security mapping (line 2 of the file).
std::string scenario_with(const fs::path& dir, const std::string& security) {
  const std::string text = test::read_text(test::paper("fig6_regulation.yaml"));
  const std::string p = (dir / "secure.yaml").string();
  std::ofstream(p) << "# network.security test\n" << text << "\n";
  // `network:` exists in the file: append the key under it through an override-free edit.
  std::string t = test::read_text(p);
  const std::string anchor = "network:\n";
  t.insert(t.find(anchor) + anchor.size(), "  security: " + security + "\n");
  std::ofstream(p) << t;
  return p;
}

int line_of_security(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind("  security:", 0) == 0) return n;
  }
  return -1;
}

}  // namespace

TEST(SecurityConfig, OffByDefault) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  EXPECT_FALSE(s.network.security.enabled);
  EXPECT_TRUE(s.network.security.pki_dir.empty());
}

TEST(SecurityConfig, PkiDirIsResolvedBesideTheScenarioFile) {
  test::TempDir dir;
  fs::create_directories(dir.path / "pki");
  const std::string p = scenario_with(dir.path, "{enabled: true, pki_dir: pki}");
  const Scenario s = load_scenario(p);
  EXPECT_TRUE(s.network.security.enabled);
  EXPECT_EQ(s.network.security.pki_dir, (fs::absolute(dir.path) / "pki").lexically_normal().string());
  // The security keys are host-local: not in the session's digest.
  const Scenario plain = load_scenario(p, {"network.security.enabled=false"});
  EXPECT_EQ(runtime::canonical_text(s), runtime::canonical_text(plain));
  // ...but recorded: scenario.resolved.yaml loads back with the same security settings.
  write_run_identity(dir.str(), s, "00000000000000ab", runtime::digest_of(runtime::canonical_text(s)));
  const Scenario back = load_scenario(dir.str() + "/scenario.resolved.yaml");
  EXPECT_TRUE(back.network.security.enabled);
  EXPECT_EQ(back.network.security.pki_dir, s.network.security.pki_dir);
}

TEST(SecurityConfig, BadKeysNameFileLineAndKey) {
  test::TempDir dir;
  fs::create_directories(dir.path / "pki");
  {
    const std::string p = scenario_with(dir.path, "{enabled: true}");
    const std::string e = error_of(p, {});
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of_security(p)) + ": network.security.pki_dir: required key is missing"),
              std::string::npos)
        << e;
  }
  {
    const std::string p = scenario_with(dir.path, "{enabled: true, pki_dir: nowhere}");
    const std::string e = error_of(p, {});
    EXPECT_NE(e.find(":" + std::to_string(line_of_security(p)) +
                     ": network.security.pki_dir: expected the directory made by scripts/make-pki.sh, got 'nowhere' "
                     "(no such directory)"),
              std::string::npos)
        << e;
  }
  {
    std::ofstream(dir.path / "afile") << "x";
    const std::string p = scenario_with(dir.path, "{enabled: true, pki_dir: afile}");
    EXPECT_NE(error_of(p, {}).find("(not a directory)"), std::string::npos);
  }
  {
    const std::string p = scenario_with(dir.path, "{enabled: yes, pki_dir: pki}");
    EXPECT_NE(error_of(p, {}).find("network.security.enabled: expected true or false, got 'yes'"), std::string::npos);
  }
  {
    const std::string p = scenario_with(dir.path, "{enabled: true, pki_dri: pki}");
    const std::string e = error_of(p, {});
    EXPECT_NE(e.find("network.security.pki_dri: unknown key, did you mean 'pki_dir'?"), std::string::npos) << e;
  }
  {  // --set: named as the override
    const std::string e = error_of(test::paper("fig6_regulation.yaml"), {"network.security.enabled=true"});
    EXPECT_NE(e.find("network.security.pki_dir: required key is missing"), std::string::npos) << e;
  }
  // Switched off, a missing directory is not an error (it is not used).
  const std::string p = scenario_with(dir.path, "{enabled: false, pki_dir: nowhere}");
  EXPECT_NO_THROW(load_scenario(p));
}
