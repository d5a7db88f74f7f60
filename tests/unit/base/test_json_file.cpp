// Bounded JSON files (core/base/json_file.hpp): depth checked on the text before parsing, size and
// file kind through read_regular_file, and typed fields that name the file and key.
#include <gtest/gtest.h>

#include <fstream>

#include "core/base/json_file.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(JsonFile, DepthIsCountedOutsideStrings) {
  EXPECT_FALSE(json_depth_problem(R"({"a": [[1, 2], {"b": "[[[[[[["}]})", 3));
  EXPECT_EQ(json_depth_problem(R"({"a": [[[1]]]})", 3), "nested deeper than 3 levels");
  EXPECT_FALSE(json_depth_problem(R"({"a": "\"[[[["})", 1));  // an escaped quote stays in the string
  EXPECT_FALSE(json_depth_problem(std::string(64, '[') + std::string(64, ']')));
  EXPECT_TRUE(json_depth_problem(std::string(65, '[') + std::string(65, ']')));
}

TEST(JsonFile, ADeepDocumentIsRefusedBeforeItIsParsed) {
  test::TempDir dir;
  const std::string path = dir.str() + "/summary.json";
  std::ofstream(path) << "{\"a\":" << std::string(300000, '[') << std::string(300000, ']') << "}";
  const JsonFile f = read_json_object_file(path);
  EXPECT_EQ(f.error, "nested deeper than 64 levels");
  EXPECT_TRUE(f.value.is_null());
  std::ofstream(path) << "[1, 2]";
  EXPECT_EQ(read_json_object_file(path).error, "not a JSON object");
  std::ofstream(path) << "{\"samples\": 3";
  EXPECT_EQ(read_json_object_file(path).error, "not valid JSON");
  std::ofstream(path) << "{\"samples\": 3}";
  EXPECT_EQ(read_json_object_file(path, 5).error, "file too large (14 bytes, at most 5)");
  EXPECT_EQ(read_json_object_file(path).value["samples"], 3);
}

TEST(JsonFile, FieldsHaveTheirTypeOrNameFileAndKey) {
  const auto j = nlohmann::json::parse(R"({"n": 3, "x": 2.5, "s": "run", "b": true, "big": 1e300, "neg": -9.3e18,
                                          "null": null, "text": "x"})");
  EXPECT_EQ(json_field(j, "n", std::int64_t{0}, "f.json"), 3);
  EXPECT_EQ(json_field(j, "missing", std::int64_t{7}, "f.json"), 7);
  EXPECT_EQ(json_field(j, "null", std::int64_t{7}, "f.json"), 7);
  EXPECT_EQ(json_field(j, "x", 0.0, "f.json"), 2.5);
  EXPECT_EQ(json_field(j, "s", std::string(), "f.json"), "run");
  EXPECT_TRUE(json_field(j, "b", false, "f.json"));
  auto error = [&](const char* key, auto fallback) {
    try {
      json_field(j, key, fallback, "f.json");
    } catch (const JsonFieldError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("text", std::int64_t{0}), "f.json: text: expected a whole number, got \"x\"");
  EXPECT_EQ(error("x", std::int64_t{0}), "f.json: x: expected a whole number, got 2.5");
  EXPECT_EQ(error("big", std::int64_t{0}), "f.json: big: expected a whole number, got 1e+300");
  EXPECT_EQ(error("neg", std::int64_t{0}), "f.json: neg: expected a whole number, got -9.3e+18");
  EXPECT_EQ(error("n", std::string()), "f.json: n: expected a string, got 3");
  EXPECT_EQ(error("s", false), "f.json: s: expected true or false, got \"run\"");
  EXPECT_EQ(error("s", 0.0), "f.json: s: expected a number, got \"run\"");
}
