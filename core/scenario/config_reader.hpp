// MapReader: the strict reader of one YAML mapping of a scenario (docs/design.md §5). Every read
// key is remembered; finish() rejects the rest (with a "did you mean" guess). Every error names
// the file (or the --set that wrote the key), the line, the key path and the expected range.
// Shared by the scenario sections that live in their own files (faults, expectations, security).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/scenario/config.hpp"
#include "core/base/edit_distance.hpp"
#include "core/base/number_text.hpp"
#include "core/base/utf8.hpp"

namespace doblab::config {


struct Source {
  std::string file;  // as shown in messages (printable)
  // key path -> the --set key path that wrote it: the overridden paths themselves and the
  // mappings a --set created on its way ("bogus" for --set bogus.deep.key=1).
  std::map<std::string, std::string> overridden;

  std::string where(const std::string& path, const YAML::Node& node) const {
    for (const auto& [o, spec] : overridden) {
      if (path == o || path.rfind(o + ".", 0) == 0 || path.rfind(o + "[", 0) == 0) {
        return "--set " + spec;
      }
    }
    std::string loc = file;
    if (node.IsDefined() && node.Mark().line >= 0) loc += ":" + std::to_string(node.Mark().line + 1);
    return loc;
  }
};

// A scalar is "plain" when written without quotes or tag (yaml-cpp's non-specific tag "?").
inline bool is_plain(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "?"; }

inline std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) {
    std::string v = printable(n.Scalar());
    if (v.size() > 80) v = v.substr(0, 77) + "...";
    if (is_plain(n)) return "'" + v + "'";
    if (n.Tag() == "!") return "the quoted string '" + v + "'";
    return "'" + v + "' tagged " + printable(n.Tag());
  }
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

inline std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Walks one YAML mapping, remembers which keys were read, and rejects the rest.
class MapReader {
 public:
  MapReader(YAML::Node node, std::string path, const Source& src)
      : node_(std::move(node)), path_(std::move(path)), src_(src) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
      fail_at(path_.empty() ? std::string("(top level)") : path_, node_, "expected a mapping", node_);
    }
  }

  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void fail_at(const std::string& path, const YAML::Node& at, const std::string& expected,
                            const YAML::Node& got, const std::string& note = "") const {
    throw ConfigError(src_.where(path, at) + ": " + path + ": " + expected + ", got " + show(got) +
                      (note.empty() ? "" : " (" + note + ")"));
  }
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& note = "") const {
    YAML::Node v = raw(key);
    fail_at(key_path(key), v.IsDefined() ? v : node_, "expected " + expected, v, note);
  }
  [[noreturn]] void missing(const std::string& key, const std::string& expected) const {
    // A required key that is missing next to an unknown key that looks like it: report the typo.
    if (node_.IsDefined() && node_.IsMap()) {
      for (auto it = node_.begin(); it != node_.end(); ++it) {
        const std::string k = it->first.Scalar();
        if (k != key && !used_.count(k) && closest_match(k, {key})) {
          throw ConfigError(src_.where(key_path(k), it->first) + ": " + printable(key_path(k)) +
                            ": unknown key, did you mean '" + key + "'? (" + key_path(key) +
                            " is required: " + expected + ")");
        }
      }
    }
    throw ConfigError(src_.where(key_path(key), node_) + ": " + key_path(key) +
                      ": required key is missing (expected " + expected + ")");
  }

  bool has(const std::string& key) {
    used_.insert(key);
    return raw(key).IsDefined();
  }
  bool has_non_null(const std::string& key) { return has(key) && !raw(key).IsNull(); }
  // A --set wrote this key (or the mapping it is in): a conflict is blamed on that --set.
  bool overridden(const std::string& key) const { return src_.where(key_path(key), YAML::Node()).rfind("--set ", 0) == 0; }
  std::string where(const std::string& key) { return src_.where(key_path(key), raw(key)); }
  YAML::Node raw(const std::string& key) const {
    if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& map = node_;
    YAML::Node v = map[key];
    // yaml-cpp returns an invalid "zombie" node for a missing key: normalise to Undefined.
    return v.IsDefined() ? v : YAML::Node(YAML::NodeType::Undefined);
  }
  MapReader child(const std::string& key) {
    used_.insert(key);
    return MapReader(raw(key), key_path(key), src_);
  }

  double number(const std::string& key, std::optional<double> def, double lo, double hi,
                bool lo_open = false, bool hi_open = false, const std::string& why = "") {
    const std::string expected = range_text(lo, hi, lo_open, hi_open) + (why.empty() ? "" : " (" + why + ")");
    if (!has(key) || raw(key).IsNull()) {
      if (def) return *def;
      if (!has(key)) missing(key, expected);
      fail(key, expected);
    }
    double v = scalar_number(key, expected);
    if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) fail(key, expected);
    return v;
  }
  std::optional<double> optional_number(const std::string& key, double lo, double hi, bool lo_open,
                                        bool hi_open, const std::string& why = "") {
    if (!has(key) || raw(key).IsNull()) return std::nullopt;
    const std::string expected =
        range_text(lo, hi, lo_open, hi_open) + " or null" + (why.empty() ? "" : " (" + why + ")");
    double v = scalar_number(key, expected);
    if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) fail(key, expected);
    return v;
  }
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> def, std::int64_t lo,
                       std::int64_t hi) {
    const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!has(key) || raw(key).IsNull()) {
      if (def) return *def;
      if (!has(key)) missing(key, expected);
      fail(key, expected);
    }
    return scalar_integer(key, expected, lo, hi);
  }
  std::optional<std::int64_t> optional_integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    if (!has(key) || raw(key).IsNull()) return std::nullopt;
    return scalar_integer(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] or null",
                          lo, hi);
  }
  bool boolean(const std::string& key, bool def) {
    if (!has(key) || raw(key).IsNull()) return def;
    YAML::Node v = raw(key);
    if (is_plain(v)) {
      const std::string& t = v.Scalar();
      if (t == "true" || t == "True" || t == "TRUE") return true;
      if (t == "false" || t == "False" || t == "FALSE") return false;
    }
    fail(key, "true or false", v.IsScalar() && !is_plain(v) ? "write it plain, without quotes or tags" : "");
  }
  std::string string(const std::string& key, std::optional<std::string> def) {
    if (!has(key) || raw(key).IsNull()) {
      if (def) return *def;
      if (!has(key)) missing(key, "a string");
      fail(key, "a string");
    }
    YAML::Node v = raw(key);
    if (!v.IsScalar() || v.Scalar().empty()) fail(key, "a non-empty string");
    // plain ("?"), quoted ("!") or !!str; any other tag (!!binary, !custom) is not read as meant
    if (v.Tag() != "?" && v.Tag() != "!" && v.Tag() != "tag:yaml.org,2002:str") {
      fail(key, "a non-empty string", "a YAML tag is not accepted");
    }
    const std::string& t = v.Scalar();
    if (!is_valid_utf8(t)) fail(key, "a non-empty string", "not valid UTF-8");
    if (first_control_char(t) != std::string::npos) fail(key, "a non-empty string", "contains a control character");
    if (t.size() > 4096) fail(key, "a string of at most 4096 bytes");
    return t;
  }
  template <class E>
  E choice(const std::string& key, std::optional<E> def, const std::vector<std::pair<const char*, E>>& options) {
    std::string expected = "one of";
    for (std::size_t i = 0; i < options.size(); ++i) expected += (i ? " | " : " ") + std::string(options[i].first);
    if (!has(key) || raw(key).IsNull()) {
      if (def) return *def;
      if (!has(key)) missing(key, expected);
      fail(key, expected);
    }
    YAML::Node v = raw(key);
    if (v.IsScalar()) {
      for (const auto& [name, value] : options) {
        if (v.Scalar() == name) return value;
      }
    }
    fail(key, expected);
  }

  // Unknown keys are errors: a typo must never be silently ignored.
  void finish(const std::vector<std::string>& allowed_hint = {}) const {
    if (!node_.IsDefined() || !node_.IsMap()) return;
    std::vector<std::string> allowed(used_.begin(), used_.end());
    allowed.insert(allowed.end(), allowed_hint.begin(), allowed_hint.end());
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!used_.count(key)) {
        std::string known;
        for (const auto& k : allowed) known += (known.empty() ? "" : ", ") + k;
        const auto guess = closest_match(key, allowed);
        throw ConfigError(src_.where(key_path(key), it->first) + ": " + printable(key_path(key)) + ": unknown key" +
                          (guess ? ", did you mean '" + *guess + "'?" : "") + " (expected one of: " + known + ")");
      }
    }
  }

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const Source& source() const { return src_; }

 private:
  static std::string range_text(double lo, double hi, bool lo_open, bool hi_open) {
    const double inf = std::numeric_limits<double>::max();
    if (lo <= -inf && hi >= inf) return "a finite number";
    if (hi >= inf) return std::string("a number ") + (lo_open ? "> " : ">= ") + fmt(lo);
    return "a number in " + std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  }
  // A number must be a plain scalar in the decimal grammar of core/base/number_text.hpp: no quotes
  // ('1.0'), no tags (!!str 1.0), no hex/octal (0x14, 0o17, 017), no .inf/.nan.
  double scalar_number(const std::string& key, const std::string& expected) {
    YAML::Node v = raw(key);
    if (!v.IsScalar()) fail(key, expected);
    if (!is_plain(v)) fail(key, expected, "a number must be written plain, without quotes or tags");
    const NumberText r = read_number_text(v.Scalar());
    if (!r.value) fail(key, expected, r.note);
    return *r.value;
  }
  std::int64_t scalar_integer(const std::string& key, const std::string& expected, std::int64_t lo,
                              std::int64_t hi) {
    YAML::Node v = raw(key);
    if (!v.IsScalar()) fail(key, expected);
    if (!is_plain(v)) fail(key, expected, "a number must be written plain, without quotes or tags");
    const NumberText r = read_number_text(v.Scalar());
    if (!r.value) fail(key, expected, r.note);
    const auto out = parse_integer_text(v.Scalar());
    if (!out || *out < lo || *out > hi) fail(key, expected);
    return *out;
  }

  YAML::Node node_;
  std::string path_;
  const Source& src_;
  std::set<std::string> used_;
};


template <class E>
using Options = std::vector<std::pair<const char*, E>>;

// What the scenario's readers share (README "Configuration reference"): the ranges of physical
// parameters, times and whole-sample delays, the jitter distributions, and k = round(t/T_s)
// (faults and expectation windows take effect at sample boundaries).
inline constexpr double kPhysMin = 1e-9, kPhysMax = 1e6;  // inertias, torque constants, v_s
inline constexpr double kTimeMax = 1e6;                   // s (the longest duration)
inline constexpr int kMaxDelaySamples = 1000;
inline const Options<JitterDistribution> kJitter{{"uniform", JitterDistribution::uniform},
                                                 {"normal", JitterDistribution::normal},
                                                 {"exponential", JitterDistribution::exponential}};
inline std::int64_t sample_of(double t, double ts) { return static_cast<std::int64_t>(std::llround(t / ts)); }

// A delay's `samples`, `fraction` and optional `jitter` {distribution, scale} from `m`
// (network.state_delay / command_delay and a `delay` fault); `m` is not finished here.
inline void read_delay_fields(MapReader& m, DelayParams& d) {
  d.samples = static_cast<int>(m.integer("samples", 0, 0, kMaxDelaySamples));
  d.fraction = m.number("fraction", 0.0, 0.0, 1.0, false, true);
  d.jitter.reset();
  if (m.has_non_null("jitter")) {
    MapReader j = m.child("jitter");
    JitterParams jp;
    jp.distribution = j.choice("distribution", std::optional(JitterDistribution::uniform), kJitter);
    jp.scale = j.number("scale", std::nullopt, 0.0, kMaxDelaySamples);
    j.finish();
    d.jitter = jp;
  }
}

}  // namespace doblab::config
