// The CLI's top level: every failure is one line and an exit class (2 bad input, 1 failure).
#include <gtest/gtest.h>

#include <fstream>

#include "tests/unit/test_support.hpp"

using doblab::test::doblab_bin;
using doblab::test::run_command;

TEST(CliMain, ExitClassesAndOneLineMessages) {
  auto r = run_command(doblab_bin() + " $(printf '\\377')");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("doblab: unknown command '\\xFF'\n", 0), 0u) << r.output;
  r = run_command(doblab_bin() + " simulate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "doblab simulate: missing CONFIG (a scenario YAML file) (see doblab simulate --help)\n");
  // an output directory that cannot be created: a failure (1), not a crash
  doblab::test::TempDir dir;
  std::ofstream(dir.str() + "/file") << "x";
  r = run_command(doblab_bin() + " simulate " + doblab::test::paper("fig5.yaml") + " --out " + dir.str() + "/file/run");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.rfind("doblab simulate: error: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("Not a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
  // a config error is 2, and names the file
  r = run_command(doblab_bin() + " simulate " + dir.str());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "doblab simulate: config error: " + dir.str() + ": is a directory, expected a regular file\n");
}
