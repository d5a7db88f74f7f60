// CSV data behind the paper's figures, for `doblab analyze --export DIR`:
//   inner_response.csv  family,domain,alpha,g_dob,x,omega,S,T — |S_i|, |T_i| discrete (z = e^{jωT_s},
//                       the configured loop) and continuous (Eq. 1/2) for several α (family
//                       "alpha") and several g_DOb (family "g"): Figs. 3–4;
//   root_locus_alpha.csv / root_locus_g.csv  domain,param,re,im — closed-loop poles (discrete: z,
//                       continuous: s) versus α and versus g_DOb: Fig. 5;
//   summary.json        the analysis JSON.
#pragma once

#include <string>
#include <vector>

#include "core/analysis/analyzer.hpp"

namespace doblab::analysis {

// Returns the paths written.
std::vector<std::string> export_analysis_data(const AnalysisResult& r, const std::string& dir);

}  // namespace doblab::analysis
