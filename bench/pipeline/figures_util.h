#pragma once
/// \file figures_util.h
/// Small helpers shared by the figure tools of bench/pipeline (consolidation_figures,
/// edge_diagnostics): comma-separated argument lists and sample quantiles.

#include <algorithm>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace rfeps::figures {

/// "a,b,c" -> {"a", "b", "c"}.
inline std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ',')) out.push_back(t);
  return out;
}

/// The q-quantile of v (lower order statistic; 0 for an empty v).
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace rfeps::figures
