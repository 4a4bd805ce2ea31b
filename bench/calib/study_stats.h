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

/// The q-quantile (0 <= q <= 1) as the sorted value at index floor(q (n - 1) + 0.5) (nearest
/// rank); NaN for no values.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(at + 0.5)];
}

/// Largest value; NaN for no values.
inline double worst(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

}  // namespace handkin::bench
