#include "core/scenario/yaml_structure.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <map>
#include <optional>
#include <sstream>
#include <vector>

namespace doblab {
namespace {

int line_of(const YAML::Mark& m) { return m.line >= 0 ? m.line + 1 : 0; }

class StructureCheck : public YAML::EventHandler {
 public:
  explicit StructureCheck(const std::string& text) : text_(text) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      throw YamlStructureError(line_of(mark), "",
                               "a second YAML document ('---') is not supported: one scenario per file");
    }
  }
  void OnDocumentEnd() override { throw_first(); }
  void throw_first() const {
    if (first_) throw *first_;
  }

  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override {
    if (key_expected()) {
      note(mark, top().path, "an empty (null) key is not supported");
      take_key("");
      return;
    }
    node(mark);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (key_expected()) {
      note(mark, top().path, "YAML aliases (*name) are not supported: write the value out");
      take_key("");
      return;
    }
    note(mark, current_path(), "YAML aliases (*name) are not supported: write the value out");
    node(mark);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& value) override {
    check_quote_closed(mark);
    if (key_expected()) {
      Frame& f = top();
      const std::string path = join(f.path, value);
      const auto [it, fresh] = f.keys.emplace(value, line_of(mark));
      if (!fresh) note(mark, path, "duplicate key (first given at line " + std::to_string(it->second) + ")");
      take_key(value);
      count(mark);
      return;
    }
    node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Frame {
    bool is_map = false;
    bool expect_key = true;
    std::string path;
    std::string pending_key;
    std::size_t index = 0;
    std::map<std::string, int> keys;  // key -> line
  };

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  Frame& top() { return stack_.back(); }
  bool key_expected() const { return !stack_.empty() && stack_.back().is_map && stack_.back().expect_key; }
  std::string current_path() const {
    if (stack_.empty()) return "";
    const Frame& f = stack_.back();
    if (!f.is_map) return f.path + "[" + std::to_string(f.index) + "]";
    return f.expect_key ? f.path : join(f.path, f.pending_key);
  }
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& path, const std::string& msg) const {
    throw YamlStructureError(line_of(mark), path, msg);
  }
  // A finding reported once the document has parsed: a syntax error found later wins, because
  // yaml-cpp emits odd events while it recovers from one (`[1, 2` looks like a complex key).
  void note(const YAML::Mark& mark, const std::string& path, const std::string& msg) {
    if (!first_) first_.emplace(line_of(mark), path, msg);
  }
  void take_key(const std::string& key) {
    top().pending_key = key;
    top().expect_key = false;
  }
  void count(const YAML::Mark& mark) {
    if (++nodes_ > kMaxYamlNodes) {
      fail(mark, current_path(), "too many YAML nodes (at most " + std::to_string(kMaxYamlNodes) + ")");
    }
  }
  // A value node (scalar, null or the start of a collection) in the current collection; returns
  // its key path.
  std::string node(const YAML::Mark& mark) {
    count(mark);
    const std::string path = current_path();
    if (!stack_.empty()) {
      Frame& f = top();
      if (f.is_map) {
        f.expect_key = true;
      } else {
        ++f.index;
      }
    }
    return path;
  }
  void open(const YAML::Mark& mark, bool is_map) {
    Frame f;
    f.is_map = is_map;
    if (key_expected()) {
      note(mark, top().path, "a mapping or list as a key is not supported");
      f.path = top().path + ".?";
      take_key("?");
      count(mark);
    } else {
      f.path = node(mark);
    }
    if (static_cast<int>(stack_.size()) >= kMaxYamlDepth) {
      fail(mark, f.path, "nesting deeper than " + std::to_string(kMaxYamlDepth) + " levels");
    }
    stack_.push_back(std::move(f));
  }
  // yaml-cpp accepts `key: 'text` + newline + EOF and swallows the rest of the file into the
  // string; a quoted scalar must find its closing quote.
  void check_quote_closed(const YAML::Mark& mark) const {
    if (mark.pos < 0) return;
    std::size_t i = static_cast<std::size_t>(mark.pos);
    if (i < text_.size() && text_[i] == '!') {  // an explicit tag before the scalar
      while (i < text_.size() && text_[i] != ' ' && text_[i] != '\t' && text_[i] != '\n') ++i;
      while (i < text_.size() && (text_[i] == ' ' || text_[i] == '\t')) ++i;
    }
    if (i >= text_.size() || (text_[i] != '\'' && text_[i] != '"')) return;
    const char q = text_[i];
    for (std::size_t j = i + 1; j < text_.size(); ++j) {
      if (q == '"' && text_[j] == '\\') {
        ++j;  // an escaped character
      } else if (text_[j] == q) {
        if (q == '\'' && j + 1 < text_.size() && text_[j + 1] == '\'') {
          ++j;  // '' is an escaped quote
        } else {
          return;
        }
      }
    }
    fail(mark, current_path(), std::string("unterminated quoted string (no closing ") + q + ")");
  }

  const std::string& text_;
  std::optional<YamlStructureError> first_;
  std::vector<Frame> stack_;
  int documents_ = 0;
  long nodes_ = 0;
};

}  // namespace

void check_yaml_structure(const std::string& text) {
  std::istringstream in(text);
  StructureCheck check(text);
  try {
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(check)) {
    }
  } catch (const YAML::Exception& e) {
    throw YamlStructureError(line_of(e.mark), "", "YAML syntax error: " + e.msg);
  }
  check.throw_first();
}

}  // namespace doblab
