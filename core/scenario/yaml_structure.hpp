// What yaml-cpp accepts silently but a scenario file must not contain, checked on the event
// stream before the document is loaded: a second document (`---`), a duplicate key (yaml-cpp
// keeps the first), an alias (`*name`, also the way to build a cyclic or exponentially large
// tree), a complex or empty key, nesting deeper than kMaxYamlDepth, more than kMaxYamlNodes
// nodes, and a quoted scalar whose closing quote is missing (yaml-cpp then swallows the rest of
// the file into the string when the file ends with a newline).
#pragma once

#include <stdexcept>
#include <string>

namespace doblab {

inline constexpr int kMaxYamlDepth = 32;
inline constexpr long kMaxYamlNodes = 200000;

class YamlStructureError : public std::runtime_error {
 public:
  YamlStructureError(int line, std::string key_path, const std::string& message)
      : std::runtime_error(message), line_(line), key_path_(std::move(key_path)) {}
  int line() const { return line_; }                       // 1-based; 0 = unknown
  const std::string& key_path() const { return key_path_; }  // "" = not inside a mapping

 private:
  int line_;
  std::string key_path_;
};

// Throws YamlStructureError (syntax errors too, as "YAML syntax error: …").
void check_yaml_structure(const std::string& text);

}  // namespace doblab
