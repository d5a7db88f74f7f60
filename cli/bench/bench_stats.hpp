// Statistics over the repetitions of one `doblab bench` figure: each repetition's result is a
// JSON object; a figure is the median (or the sum) of the number at one JSON pointer across them.
// Missing or non-numeric values are skipped; nothing left gives NaN, written as null.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace doblab::bench {

// The middle value (mean of the two middle ones for an even count); NaN for none.
double median(std::vector<double> v);
// x, or null when not finite (JSON has no NaN).
nlohmann::json num_or_null(double x);
// Median over repetitions of the number at `ptr` (JSON pointer, "/timing/x") in each.
double median_at(const std::vector<nlohmann::json>& reps, const std::string& ptr);
// Sum over repetitions of the number at `ptr`; NaN when no repetition has it.
double sum_at(const std::vector<nlohmann::json>& reps, const std::string& ptr);
// a / b; NaN when either is not finite or b == 0.
double ratio(double a, double b);

// The percentile keys of every latency object: p50, p90, p99, p99_9, max.
extern const std::vector<std::string> kPctKeys;
// {p50: median over reps of ptr/p50, ...} for each of kPctKeys.
nlohmann::json median_pct(const std::vector<nlohmann::json>& reps, const std::string& ptr);

}  // namespace doblab::bench
