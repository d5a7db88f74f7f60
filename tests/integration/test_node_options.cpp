// The nodes check --http and --warm-start while parsing their options, before they wait for a
// session (with none on the domain they would wait the whole match timeout), and simulate
// refuses an empty --out: exit 2 at once, naming the option.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "tests/integration/run_support.hpp"

using namespace doblab::test;

TEST(NodeOptions, NodesAndSimulateCheckTheirOptionsBeforeAnythingStarts) {
  TempDir d;
  const std::string bin = std::string(DOBLAB_BIN_DIR) + "/";
  const std::string cfg = " --config " + paper("fig6_regulation.yaml") + " --match-timeout 30";
  // Without a session on the domain these would wait 30 s for one; they must fail at once.
  auto r = run_command("timeout 20 " + bin + "doblab-monitor" + cfg + " --out " + d.str() + "/m --http abc");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--http: 'abc': expected [ADDR:]PORT"), std::string::npos) << r.output;

  const std::string fifo = d.str() + "/checkpoint";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = run_command("timeout 20 " + bin + "doblab-controller" + cfg + " --warm-start " + fifo);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--warm-start " + fifo + ": is a FIFO (named pipe)"), std::string::npos) << r.output;

  r = run_command(doblab_bin() + " simulate " + paper("fig6_regulation.yaml") + " --out ''");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out: expected a directory, got an empty path"), std::string::npos) << r.output;
}
