/// @file robust.hpp
/// Robust statistics shared by the estimators and the detectors: the median, and the medians of
/// the distributions that turn a median of residuals into a scale for Gaussian noise (a
/// residual's median absolute value over kMedianAbsNormal estimates its standard deviation,
/// whatever a few gross outliers do).
#pragma once

#include <algorithm>
#include <vector>

namespace pantilt::detail {

/// The median of |x| for x ~ N(0, 1), Phi^-1(3/4): the median absolute deviation over it is a
/// standard deviation (1 / 0.6745 = 1.4826).
inline constexpr double kMedianAbsNormal = 0.6744897501960817;
/// The median of |x| for x ~ N(0, I_2), the chi distribution of 2 degrees of freedom: a pixel
/// residual's norm, sqrt(2 ln 2).
inline constexpr double kMedianNorm2 = 1.1774100225154747;
/// The median of |x| for x ~ N(0, I_3), the chi distribution of 3 degrees of freedom: a 3D
/// whitened residual's norm (sqrt of chi-square(3)'s median 2.36597).
inline constexpr double kMedianNorm3 = 1.5381722544550522;
/// The median of a chi-square of 1 degree of freedom, kMedianAbsNormal^2.
inline constexpr double kMedianChiSquare1 = 0.4549364231195727;

/// The median of |x| for x ~ N(0, I_d), d = 1, 2 or 3 (the norm of d unit normal rows).
inline double median_norm(int dimensions) {
  return dimensions == 1 ? kMedianAbsNormal : dimensions == 2 ? kMedianNorm2 : kMedianNorm3;
}

/// The median of `values` as the estimators take it: the element at index n / 2 once sorted
/// (the upper of the two middle ones for an even count). Reorders `values`; n must be > 0.
inline double median(std::vector<double>& values) {
  const auto middle = values.begin() + long(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace pantilt::detail
