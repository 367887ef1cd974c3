#pragma once
// Closest points on segments and triangles: the nearest point of a segment to a point, the
// nearest points of two segments and the nearest point of a triangle to a point (Ericson,
// Real-Time Collision Detection, §5.1.2, §5.1.9 and §5.1.5).

#include <algorithm>
#include <utility>

#include <Eigen/Core>

namespace sketchbone {

/// The parameter t in [0, 1] of the point a + t (b - a) of segment ab nearest p (0 when the
/// segment is a point).
inline double segment_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

/// The point of segment ab nearest p.
inline Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b) {
  return a + segment_parameter(p, a, b) * (b - a);
}

/// The distance from p to segment ab.
inline double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) {
  return (p - closest_on_segment(p, a, b)).norm();
}

/// The unit direction from segment ab's point nearest p to p (a fixed perpendicular of the
/// segment when p is on it).
inline Eigen::Vector3d segment_radial(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = p - closest_on_segment(p, a, b);
  const double n = d.norm();
  return n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d((b - a).unitOrthogonal());
}

/// The closest points of segments p0p1 and q0q1: their parameters (s on p, t on q, 0..1).
inline std::pair<double, double> closest_segment_parameters(const Eigen::Vector3d& p0,
                                                            const Eigen::Vector3d& p1,
                                                            const Eigen::Vector3d& q0,
                                                            const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= 1e-300 && e <= 1e-300) return {0, 0};
  if (a <= 1e-300) return {0, std::clamp(f / e, 0.0, 1.0)};
  const double c = d1.dot(r);
  if (e <= 1e-300) return {std::clamp(-c / a, 0.0, 1.0), 0};
  const double b = d1.dot(d2), den = a * e - b * b;
  double s = den > 1e-300 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return {s, t};
}

/// The distance between segments p0p1 and q0q1.
inline double segments_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const auto [s, t] = closest_segment_parameters(p0, p1, q0, q1);
  return (p0 + s * (p1 - p0) - (q0 + t * (q1 - q0))).norm();
}

/// The point of triangle abc nearest p (by its Voronoi regions; a triangle without area
/// gives a point of its edges).
inline Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                           const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  if (!(ab.cross(ac).squaredNorm() > 0)) {  // no area: the nearest of its edges' points
    Eigen::Vector3d best = closest_on_segment(p, a, b);
    for (const auto& q : {closest_on_segment(p, b, c), closest_on_segment(p, c, a)})
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    return best;
  }
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double sum = va + vb + vc;
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

}  // namespace sketchbone
