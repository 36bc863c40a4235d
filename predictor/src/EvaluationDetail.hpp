#pragma once
// Small helpers shared by the evaluation's files (Evaluation.hpp): number formatting, the step
// count of a horizon and the median.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lhmp/mod/Format.hpp"

namespace lhmp::predictor::detail {

inline std::string fmtNum(double v) { return formatNumber(v); }

inline int horizonSteps(double horizon_s, double dt_s) {
  return static_cast<int>(std::lround(horizon_s / dt_s));
}

inline double medianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double hi = v[mid];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

}  // namespace lhmp::predictor::detail
