#include "core/analysis/export_data.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/analysis/file_output.hpp"

namespace doblab::analysis {

namespace {

// CSV text is built in memory and written by write_file_checked (every write checked).
std::ostringstream csv_buffer() {
  std::ostringstream f;
  f.precision(12);
  return f;
}

// 400 root-locus points; 40 for long delays (each point is an O(N²) root finding).
int locus_points(const PlantModel& plant) { return structured(plant) ? 40 : 400; }

std::vector<double> log_space(double lo, double hi, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, double(i) / (n - 1));
  return v;
}

void inner_rows(std::ostream& f, const char* family, const LoopParams& p) {
  const Response loop = loop_gain(p, LoopBreak::inner_open, plant_model(p, false));
  const continuous::ContinuousLoop c = continuous::ContinuousLoop::from(p);
  const double ts = p.sample_time;
  const double nyquist = std::numbers::pi / ts;
  for (double w : log_space(nyquist * 1e-4, nyquist, 300)) {
    const auto l = loop(w * ts);
    f << family << ",discrete," << p.alpha << ',' << p.dob_bandwidth << ',' << p.x() << ',' << w << ','
      << std::abs(1.0 / (1.0 + l)) << ',' << std::abs(l / (1.0 + l)) << '\n';
  }
  for (double w : log_space(nyquist * 1e-4, nyquist * 10.0, 300)) {
    const auto l = continuous::inner_loop_gain(c, w);
    f << family << ",continuous," << p.alpha << ',' << p.dob_bandwidth << ',' << p.x() << ',' << w << ','
      << std::abs(1.0 / (1.0 + l)) << ',' << std::abs(l / (1.0 + l)) << '\n';
  }
}

}  // namespace

std::vector<std::string> export_analysis_data(const AnalysisResult& r, const std::string& dir) {
  std::vector<std::string> written;
  const LoopParams& p = r.loop;
  {
    const std::string path = dir + "/inner_response.csv";
    auto f = csv_buffer();
    f << "family,domain,alpha,g_dob,x,omega,S,T\n";
    for (double k : {0.25, 0.5, 1.0, 1.5}) {
      LoopParams q = p;
      q.alpha = p.alpha * k;
      inner_rows(f, "alpha", q);
    }
    for (double k : {0.25, 0.5, 1.0, 1.5}) {
      LoopParams q = p;
      q.dob_bandwidth = p.dob_bandwidth * k;
      inner_rows(f, "g", q);
    }
    write_file_checked(path, f.str());
    written.push_back(path);
  }
  const double ts = p.sample_time;
  {
    const std::string path = dir + "/root_locus_alpha.csv";
    auto f = csv_buffer();
    f << "domain,param,re,im\n";
    const PlantModel plant = plant_model(p, true);
    const double hi = std::max(10.0 * p.alpha, 2.5 / (p.dob_bandwidth * ts));
    for (double a : log_space(1e-4, hi, locus_points(plant))) {
      LoopParams q = p;
      q.alpha = a;
      for (const auto& z : outer_poles(q, plant)) f << "discrete," << a << ',' << z.real() << ',' << z.imag() << '\n';
      continuous::ContinuousLoop c = continuous::ContinuousLoop::from(q);
      for (const auto& s : continuous::poles(c)) f << "continuous," << a << ',' << s.real() << ',' << s.imag() << '\n';
    }
    write_file_checked(path, f.str());
    written.push_back(path);
  }
  {
    const std::string path = dir + "/root_locus_g.csv";
    auto f = csv_buffer();
    f << "domain,param,re,im\n";
    const PlantModel plant = plant_model(p, true);
    const double hi = std::max(10.0 * p.dob_bandwidth, 2.5 / (p.alpha * ts));
    for (double g : log_space(1.0, hi, locus_points(plant))) {
      LoopParams q = p;
      q.dob_bandwidth = g;
      for (const auto& z : outer_poles(q, plant)) f << "discrete," << g << ',' << z.real() << ',' << z.imag() << '\n';
      continuous::ContinuousLoop c = continuous::ContinuousLoop::from(q);
      for (const auto& s : continuous::poles(c)) f << "continuous," << g << ',' << s.real() << ',' << s.imag() << '\n';
    }
    write_file_checked(path, f.str());
    written.push_back(path);
  }
  {
    const std::string path = dir + "/summary.json";
    write_file_checked(path, to_json(r).dump(2) + "\n");
    written.push_back(path);
  }
  return written;
}

}  // namespace doblab::analysis
