#include "deform/cut_cylinders.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry.h"

namespace sketchbone::deform {

using Eigen::Vector3d;

namespace {

CutRing ring_of(const Vector3d& centre, std::vector<Vector3d> polygon) {
  CutRing r;
  r.centre = centre;
  for (const auto& p : polygon) r.radius += (p - centre).norm();
  if (!polygon.empty()) r.radius /= static_cast<double>(polygon.size());
  r.polygon = std::move(polygon);
  return r;
}

void set_bounds(CutCylinder& c) {
  c.bounds.clear();
  for (std::size_t i = 0; i + 1 < c.rings.size(); ++i) {
    Eigen::AlignedBox3d box;
    for (const auto* ring : {&c.rings[i], &c.rings[i + 1]}) {
      box.extend(ring->centre);
      for (const auto& p : ring->polygon) box.extend(p);
    }
    c.bounds.push_back(box);
  }
}

}  // namespace

CutCylinder rest_cylinder(const selection::Selection& sel) {
  CutCylinder c;
  std::vector<std::size_t> order(sel.cuts.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = sel.root_at_first ? i : order.size() - 1 - i;
  for (std::size_t i : order) c.rings.push_back(ring_of(sel.cuts[i].centre, sel.cuts[i].polygon));
  for (std::size_t i = 1; i < c.rings.size(); ++i)
    c.rings[i].arc = c.rings[i - 1].arc + (c.rings[i].centre - c.rings[i - 1].centre).norm();
  set_bounds(c);
  return c;
}

CutCylinder with_tip_segment(const CutCylinder& rest, const std::vector<Vector3d>& beyond,
                             const Vector3d& toward) {
  if (rest.rings.empty() || beyond.empty()) return rest;
  const CutRing& last = rest.rings.back();
  double far = 0;
  for (const auto& p : beyond) far = std::max(far, toward.dot(p - last.centre));
  if (!(far > 0.25 * last.radius) || !std::isfinite(far)) return rest;
  CutCylinder c = rest;
  std::vector<Vector3d> polygon = last.polygon;
  for (auto& p : polygon) p += far * toward;
  c.rings.push_back(ring_of(last.centre + far * toward, std::move(polygon)));
  c.rings.back().arc = last.arc + far;
  set_bounds(c);
  return c;
}

CutCylinder posed_cylinder(const skeleton::Rig& rig, const CutCylinder& rest, const Pose& pose) {
  CutCylinder c;
  for (std::size_t i = 0; i < rest.rings.size(); ++i) {
    const double arc = i < rig.cut_arc.size() ? rig.cut_arc[i] : rig.joint_arc.back();
    const auto influences = skeleton::influences_at(rig, arc);
    std::vector<Vector3d> points = rest.rings[i].polygon;
    points.push_back(rest.rings[i].centre);
    points = skin_points(rig, pose, influences, points);
    const Vector3d centre = points.back();
    points.pop_back();
    c.rings.push_back(ring_of(centre, std::move(points)));
    c.rings.back().arc = rest.rings[i].arc;
  }
  set_bounds(c);
  return c;
}

Detection detect(const CutCylinder& posed, const std::vector<Vector3d>& positions,
                 const std::vector<int>& still, const std::vector<double>& least_depth) {
  Detection out;
  const std::size_t segments = posed.bounds.size();
  if (segments == 0) return out;
  Eigen::AlignedBox3d all;
  for (const auto& b : posed.bounds) all.extend(b);
  for (int v : still) {
    const Vector3d& p = positions[v];
    if (!all.contains(p)) continue;
    Penetration best;
    for (std::size_t i = 0; i < segments; ++i) {
      if (!posed.bounds[i].contains(p)) continue;
      const CutRing &a = posed.rings[i], &b = posed.rings[i + 1];
      const Vector3d axis = b.centre - a.centre;
      const double len2 = axis.squaredNorm();
      if (len2 <= 0) continue;
      const double t = (p - a.centre).dot(axis) / len2;
      if (t < 0 || t > 1) continue;
      const Vector3d radial = p - (a.centre + t * axis);
      const double r = (1 - t) * a.radius + t * b.radius, d = radial.norm();
      if (d >= r || r - d <= best.depth) continue;
      if (i < least_depth.size() && r - d < least_depth[i]) continue;
      best.vertex = v;
      best.segment = static_cast<int>(i);
      best.depth = r - d;
      best.outward = d > 1e-12 ? Vector3d(radial / d) : Vector3d(axis.unitOrthogonal());
    }
    if (best.vertex < 0) continue;
    out.max_depth = std::max(out.max_depth, best.depth);
    out.penetrating.push_back(best);
  }
  // The limb folding onto itself: segments far apart along it (three times their radii
  // together: a bend that tight is a fold) whose axes come closer than those radii.
  for (std::size_t i = 0; i < segments; ++i) {
    for (std::size_t j = i + 1; j < segments; ++j) {
      const CutRing &a0 = posed.rings[i], &a1 = posed.rings[i + 1];
      const CutRing &b0 = posed.rings[j], &b1 = posed.rings[j + 1];
      const double reach = 0.5 * (a0.radius + a1.radius) + 0.5 * (b0.radius + b1.radius);
      if (b0.arc - a1.arc < 3 * reach || !posed.bounds[i].intersects(posed.bounds[j])) continue;
      if (segments_distance(a0.centre, a1.centre, b0.centre, b1.centre) < reach)
        out.folds.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  }
  return out;
}

}  // namespace sketchbone::deform
