#pragma once
// Exact orientation predicates on double coordinates, filtered: the sign is computed in
// floating point and trusted when the result is larger than its worst rounding error
// (Shewchuk's static bounds, which include the rounding of the coordinate differences);
// otherwise it is computed again exactly: as an expansion of exact products where the
// coordinate differences are exact doubles, else in GMP's integers. The answer is the
// sign of the true determinant of the given doubles, never a rounding artefact, so
// geometric tests built on them agree with exact-predicate kernels (CGAL's) case by case.

#include <Eigen/Core>

namespace sketchbone {

/// The sign (-1, 0, 1) of (a - d) . ((b - d) x (c - d)): positive when d lies below the
/// plane through a, b, c seen counterclockwise from above.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d);

/// The sign (-1, 0, 1) of (a - c) x (b - c): positive when a, b, c turn counterclockwise.
int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

/// How many predicates the floating-point filter could not decide (this thread, since
/// start): for tests and benchmarks.
long exact_fallbacks();

}  // namespace sketchbone
