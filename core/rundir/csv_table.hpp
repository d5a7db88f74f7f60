// The run directory's line files read one line at a time through one bounded buffer
// (docs/record.md): the CSV files (trajectory.csv, timing.csv) by column name, the JSON-lines
// files (events.jsonl, launcher.jsonl) object by object. Memory is bounded for any run length:
// nothing but the current line is held. A line longer than kMaxRunDirLine bytes (a sparse file's
// holes read as one endless line), a FIFO or device where a file belongs, a field that is not a
// number, a row with another field count: a RunDirError naming the file and the line.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace doblab {

class RunDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxRunDirLine = 1 << 16;

// The header row of a CSV file: the columns by name.
struct CsvHeader {
  std::vector<std::string> names;
  int col(const std::string& name) const;  // −1 when absent
};

// Every data row of the CSV file `path` (blank lines skipped): `header` once with the header row
// (every `required` column present), then `row` with the line number and the fields as numbers
// (an empty field or nan is NaN).
void for_each_csv_row(const std::string& path, const std::vector<std::string>& required,
                      const std::function<void(const CsvHeader&)>& header,
                      const std::function<void(std::size_t line, const std::vector<double>& fields)>& row);

// Every JSON object of the JSON-lines file `path` with its line number (blank lines skipped);
// an absent file has none. Each line's nesting is bounded before it is parsed.
void for_each_jsonl_object(const std::string& path, const std::function<void(std::size_t line, nlohmann::json&)>& f);

}  // namespace doblab
