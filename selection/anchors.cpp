#include "selection/anchors.h"

#include <algorithm>
#include <cmath>

namespace sketchbone::selection {

using Eigen::Vector3d;

Vector3d plane_normal(const Anchor& a, double alpha, double beta) {
  const Vector3d in_tangent = std::sin(alpha) * a.tangent - std::cos(alpha) * a.binormal;
  return (std::cos(beta) * in_tangent + std::sin(beta) * a.surface.normal).normalized();
}

std::vector<Anchor> anchors_along(const Mesh& mesh, const std::vector<Vector3d>& points,
                                  const std::vector<FaceHandle>& faces, int count) {
  assert(points.size() >= 2 && faces.size() + 1 == points.size());
  std::vector<double> arc(points.size(), 0);
  for (std::size_t i = 1; i < points.size(); ++i)
    arc[i] = arc[i - 1] + (points[i] - points[i - 1]).norm();
  const double total = arc.back();
  // Tangents averaged over a window of about one anchor spacing, so that the zigzag of a
  // discrete path does not turn the planes.
  const double window = 0.5 * total / std::max(count - 1, 1);
  auto point_at = [&](double s) {
    s = std::clamp(s, 0.0, total);
    const std::size_t i = std::min<std::size_t>(
        std::upper_bound(arc.begin(), arc.end(), s) - arc.begin(), points.size() - 1);
    const std::size_t seg = std::max<std::size_t>(i, 1) - 1;
    const double len = arc[seg + 1] - arc[seg];
    const double t = len > 0 ? (s - arc[seg]) / len : 0;
    return std::make_pair(Vector3d(points[seg] + t * (points[seg + 1] - points[seg])), seg);
  };
  std::vector<Anchor> anchors;
  for (int k = 0; k < count; ++k) {
    const double s = count > 1 ? total * k / (count - 1) : 0;
    const auto [p, seg] = point_at(s);
    Anchor a;
    FaceHandle f = faces[seg];
    if (!f.is_valid()) f = faces[std::min(seg + 1, faces.size() - 1)];
    a.surface = surface_point(mesh, f, p);
    a.arc_length = s;
    Vector3d t = point_at(s + window).first - point_at(s - window).first;
    const Vector3d& n = a.surface.normal;
    t -= t.dot(n) * n;
    if (t.norm() < 1e-12)
      t = (points.back() - points.front()) - (points.back() - points.front()).dot(n) * n;
    a.tangent = t.normalized();
    a.binormal = n.cross(a.tangent);
    anchors.push_back(a);
  }
  return anchors;
}

}  // namespace sketchbone::selection
