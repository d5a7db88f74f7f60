// JSON documents read from files with bounds (summary.json, run.json, a checkpoint): the path
// must be a regular file (regular_file.hpp: a FIFO never blocks), at most `max_bytes` long and
// nested at most `max_depth` arrays/objects deep. The depth is checked on the text before it is
// parsed: parsing and destroying a document recurses once per level, and 300 000 levels in a
// summary.json crashed the dashboard and `plot` (stack overflow).
// json_field() reads one field of the expected type or names the file and key.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace doblab {

inline constexpr std::size_t kMaxJsonFileBytes = 64u << 20;
inline constexpr int kMaxJsonDepth = 64;

struct JsonFile {
  nlohmann::json value;               // an object; null on error
  std::optional<std::string> error;   // "file not found", "nested deeper than 64 levels", …
};

// The file's JSON object, or why not (not found, not regular, too large, too deep, not JSON,
// not an object).
JsonFile read_json_object_file(const std::string& path, std::size_t max_bytes = kMaxJsonFileBytes,
                               int max_depth = kMaxJsonDepth);

// Why `text` nests deeper than max_depth (brackets outside strings counted), or nullopt.
std::optional<std::string> json_depth_problem(std::string_view text, int max_depth = kMaxJsonDepth);

// A wrong-typed field of a JSON file (std::invalid_argument: "PATH: KEY: expected …, got …").
class JsonFieldError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// j[key] as T (a number type, bool or std::string), `fallback` when absent or null; any other
// type throws JsonFieldError naming `path` and `key`. Integers must be whole and in range.
template <class T>
T json_field(const nlohmann::json& j, const std::string& key, const T& fallback, const std::string& path);

}  // namespace doblab
