// The structural YAML checks, on their own: line and key path of each finding.
#include <gtest/gtest.h>

#include "core/scenario/yaml_structure.hpp"

using namespace doblab;

namespace {
struct Finding {
  int line = -1;
  std::string path, message;
};
Finding check(const std::string& text) {
  try {
    check_yaml_structure(text);
  } catch (const YamlStructureError& e) {
    return {e.line(), e.key_path(), e.what()};
  }
  return {};
}
}  // namespace

TEST(YamlStructure, AcceptsOrdinaryDocuments) {
  EXPECT_EQ(check("a: 1\nb: {c: [1, 2, {d: 3}], e: 'x'}\n").line, -1);
  EXPECT_EQ(check("").line, -1);
  EXPECT_EQ(check("a: &anchor 1\n").line, -1);  // an anchor alone is harmless
  EXPECT_EQ(check("a: 'it''s'\nb: \"q\\\"\"\n").line, -1);
}

TEST(YamlStructure, FindsEachProblemWithLineAndPath) {
  Finding f = check("a:\n  b: 1\n  c: 2\n  b: 3\n");
  EXPECT_EQ(f.line, 4);
  EXPECT_EQ(f.path, "a.b");
  EXPECT_EQ(f.message, "duplicate key (first given at line 2)");
  f = check("l: [{x: 1}, {x: 2, x: 3}]\n");
  EXPECT_EQ(f.path, "l[1].x");
  f = check("a: 1\n---\nb: 2\n");
  EXPECT_EQ(f.line, 2);
  EXPECT_EQ(f.message, "a second YAML document ('---') is not supported: one scenario per file");
  f = check("a: &x [1]\nb:\n  c: *x\n");
  EXPECT_EQ(f.line, 3);
  EXPECT_EQ(f.path, "b.c");
  f = check("a: 1\nb: 'open\nc: 2\n");
  EXPECT_EQ(f.line, 2);
  EXPECT_EQ(f.path, "b");
  EXPECT_EQ(f.message, "unterminated quoted string (no closing ')");
  f = check("a: [1, 2\n");  // a syntax error, not the complex key yaml-cpp sees while recovering
  EXPECT_EQ(f.message.rfind("YAML syntax error: ", 0), 0u) << f.message;
  EXPECT_GE(f.line, 1);
  std::string deep;
  for (int i = 0; i < kMaxYamlDepth + 1; ++i) deep += "[";
  f = check(deep + "\n");
  EXPECT_EQ(f.message, "nesting deeper than 32 levels");
  f = check("? [a]\n: 1\n");
  EXPECT_EQ(f.message, "a mapping or list as a key is not supported");
  std::string many = "[";
  for (long i = 0; i <= kMaxYamlNodes; ++i) many += "1,";
  f = check(many + "1]\n");
  EXPECT_EQ(f.message, "too many YAML nodes (at most 200000)");
}
