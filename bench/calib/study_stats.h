// Small statistics shared by the calibration studies (calib_study, intrinsics_study).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace handkin::bench {

/// Median (the upper one for an even count); NaN for no values.
inline double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Largest value; NaN for no values.
inline double worst(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

}  // namespace handkin::bench
