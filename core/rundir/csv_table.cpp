#include "core/rundir/csv_table.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/base/json_file.hpp"
#include "core/base/line_reader.hpp"
#include "core/base/regular_file.hpp"
#include "core/base/utf8.hpp"

namespace doblab {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_field(const std::string& text, const std::string& file, std::size_t line, const std::string& column) {
  if (text.empty() || text == "nan" || text == "NaN") return std::numeric_limits<double>::quiet_NaN();
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || end != text.c_str() + text.size() || errno == ERANGE) {  // a NUL ends no field
    throw RunDirError(file + ":" + std::to_string(line) + ": column '" + column + "': expected a number, got '" +
                      printable(text) + "'");
  }
  return v;
}

// Each line of `path` with its 1-based number, through one bounded buffer.
template <class F>
void for_each_line(const std::string& path, F&& f) {
  if (const auto why = regular_file_problem(path)) throw RunDirError(path + ": " + *why);
  LineReader in(path, kMaxRunDirLine);
  if (!in.is_open()) throw RunDirError(path + ": cannot read");
  std::string_view view;
  for (LineReader::Status st; (st = in.next(view)) != LineReader::Status::end;) {
    if (st == LineReader::Status::too_long) {
      throw RunDirError(path + ":" + std::to_string(in.number()) + ": a line of more than " +
                        std::to_string(kMaxRunDirLine) + " bytes");
    }
    f(in.number(), std::string(view));
  }
}

}  // namespace

int CsvHeader::col(const std::string& name) const {
  auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

void for_each_csv_row(const std::string& path, const std::vector<std::string>& required,
                      const std::function<void(const CsvHeader&)>& header,
                      const std::function<void(std::size_t line, const std::vector<double>& fields)>& row) {
  CsvHeader h;
  bool seen = false;
  std::vector<double> fields;
  for_each_line(path, [&](std::size_t n, const std::string& line) {
    if (!seen) {
      seen = true;
      h.names = split_csv(line);
      for (const auto& r : required) {
        if (h.col(r) < 0) throw RunDirError(path + ":1: header has no column '" + r + "'");
      }
      header(h);
      return;
    }
    if (line.empty() || line == "\r") return;
    const auto f = split_csv(line);
    if (f.size() != h.names.size()) {
      throw RunDirError(path + ":" + std::to_string(n) + ": expected " + std::to_string(h.names.size()) +
                        " fields, got " + std::to_string(f.size()));
    }
    fields.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) fields[i] = parse_field(f[i], path, n, h.names[i]);
    row(n, fields);
  });
  if (!seen) throw RunDirError(path + ":1: empty file (expected a header row)");
}

void for_each_jsonl_object(const std::string& path, const std::function<void(std::size_t line, nlohmann::json&)>& f) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  for_each_line(path, [&](std::size_t n, const std::string& line) {
    if (line.empty()) return;
    if (const auto deep = json_depth_problem(line)) throw RunDirError(path + ":" + std::to_string(n) + ": " + *deep);
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw RunDirError(path + ":" + std::to_string(n) + ": not a JSON object");
    f(n, j);
  });
}

}  // namespace doblab
