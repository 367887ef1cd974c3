#pragma once
// Angles' unit, and numbers computed from input turned into counts: a double cast to int
// is undefined behaviour when it does not fit, so the clamping happens before the cast.

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sketchbone {

/// One degree in radians.
inline constexpr double kDeg = std::numbers::pi / 180;

/// round(x) clamped to [lo, hi]; lo when x is NaN.
inline int clamped_round(double x, int lo, int hi) {
  if (std::isnan(x)) return lo;
  return static_cast<int>(
      std::clamp(std::round(x), static_cast<double>(lo), static_cast<double>(hi)));
}

}  // namespace sketchbone
