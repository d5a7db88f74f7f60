#include "core/base/json_file.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/base/regular_file.hpp"

namespace doblab {

std::optional<std::string> json_depth_problem(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return "nested deeper than " + std::to_string(max_depth) + " levels";
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

JsonFile read_json_object_file(const std::string& path, std::size_t max_bytes, int max_depth) {
  JsonFile out;
  const FileText f = read_regular_file(path, max_bytes);
  if (f.error) {
    out.error = f.error;
  } else if (auto deep = json_depth_problem(f.text, max_depth)) {
    out.error = deep;
  } else {
    nlohmann::json j = nlohmann::json::parse(f.text, nullptr, false);
    if (j.is_discarded()) {
      out.error = "not valid JSON";
    } else if (!j.is_object()) {
      out.error = "not a JSON object";
    } else {
      out.value = std::move(j);
    }
  }
  return out;
}

namespace {

[[noreturn]] void wrong(const std::string& path, const std::string& key, const char* want, const nlohmann::json& got) {
  std::string shown = got.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
  throw JsonFieldError(path + ": " + key + ": expected " + want + ", got " + shown);
}

}  // namespace

template <class T>
T json_field(const nlohmann::json& j, const std::string& key, const T& fallback, const std::string& path) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return fallback;
  const nlohmann::json& v = j[key];
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) wrong(path, key, "true or false", v);
    return v.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) wrong(path, key, "a string", v);
    return v.get<std::string>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number()) wrong(path, key, "a whole number", v);
    const double d = v.get<double>();
    // 2^63 is exact in a double: anything at or past it (either sign) is out of an int64.
    if (v.is_number_float() && (d != std::floor(d) || !(std::abs(d) < 9223372036854775808.0))) {
      wrong(path, key, "a whole number", v);
    }
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) {
      wrong(path, key, "a whole number in range", v);
    }
    const std::int64_t i = v.is_number_float() ? static_cast<std::int64_t>(d) : v.get<std::int64_t>();
    if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
        (i > 0 && static_cast<std::uint64_t>(i) > static_cast<std::uint64_t>(std::numeric_limits<T>::max()))) {
      wrong(path, key, "a whole number in range", v);
    }
    return static_cast<T>(i);
  } else {
    if (!v.is_number()) wrong(path, key, "a number", v);
    return v.get<T>();
  }
}

template bool json_field<bool>(const nlohmann::json&, const std::string&, const bool&, const std::string&);
template std::string json_field<std::string>(const nlohmann::json&, const std::string&, const std::string&,
                                             const std::string&);
template std::int64_t json_field<std::int64_t>(const nlohmann::json&, const std::string&, const std::int64_t&,
                                               const std::string&);
template double json_field<double>(const nlohmann::json&, const std::string&, const double&, const std::string&);

}  // namespace doblab
