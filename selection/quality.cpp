#include "selection/quality.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/numeric.h"

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

// Parity of the hits along a ray from p (a closed mesh): odd is inside.
bool odd_hits(const MeshIndex& index, const Vector3d& p, const Vector3d& dir) {
  int hits = 0;
  double t = 0;
  for (int i = 0; i < 1000; ++i) {
    auto hit = index.caster.intersect(Ray{p, dir}, t);
    if (!hit) break;
    ++hits;
    t = hit->distance * (1 + 1e-7) + 1e-9 * index.diagonal;
  }
  return hits % 2 == 1;
}

// Inside a closed mesh: the majority of three rays' parities (a ray through an edge or a
// vertex can count a crossing twice).
bool inside_closed(const MeshIndex& index, const Vector3d& p) {
  const Vector3d dirs[3] = {Vector3d(0.5773, 0.5774, 0.5775).normalized(),
                            Vector3d(-0.6, 0.3, 0.742).normalized(),
                            Vector3d(0.21, -0.83, 0.52).normalized()};
  int votes = 0;
  for (const auto& d : dirs) votes += odd_hits(index, p, d);
  return votes >= 2;
}

double face_area(const Mesh& mesh, FaceHandle f) {
  const auto c = face_corners(mesh, f);
  return 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
}

double angle_deg(const Vector3d& a, const Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na <= 0 || nb <= 0) return 0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) / kDeg;
}

}  // namespace

Quality measure_quality(const MeshIndex& index, const Selection& sel, const QualityLimits& limits) {
  Quality q;
  const Mesh& mesh = *index.mesh;
  const auto& skel = sel.skeleton;
  const std::size_t n = skel.size();
  if (n == 0 || sel.cuts.size() != n) return q;
  std::vector<double> radius(n);
  for (std::size_t i = 0; i < n; ++i)
    radius[i] = sel.cuts[i].circumference / (2 * std::numbers::pi);

  // Far vertices: distance to the skeleton polyline against the radius interpolated there.
  for (int v : sel.roi.vertices) {
    const Vector3d p = position(mesh, VertexHandle(v));
    double best = std::numeric_limits<double>::infinity(), r = radius[0];
    if (n == 1) best = (p - skel[0]).norm();
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Vector3d d = skel[i + 1] - skel[i];
      const double l2 = d.squaredNorm();
      const double t = l2 > 0 ? std::clamp((p - skel[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
      const double dist = (p - (skel[i] + t * d)).norm();
      if (dist < best) best = dist, r = (1 - t) * radius[i] + t * radius[i + 1];
    }
    if (best > limits.far_radii * r) ++q.far_vertices;
  }
  if (!sel.roi.vertices.empty())
    q.far_fraction = static_cast<double>(q.far_vertices) / sel.roi.vertices.size();

  // The ROI's area (faces with every corner in it, each counted at its lowest corner)
  // against the cut cylinder's side; the faces are found from the ROI's vertices, so the
  // cost grows with the region, not with the mesh.
  double roi_area = 0;
  for (int v : sel.roi.vertices) {
    for (auto f : mesh.vf_range(VertexHandle(v))) {
      bool all = true, lowest = true;
      for (auto c : mesh.fv_range(f)) {
        all = all && sel.roi.vertex_in[c.idx()];
        lowest = lowest && c.idx() >= v;
      }
      if (all && lowest) roi_area += face_area(mesh, f);
    }
  }
  double cylinder = 0;
  for (std::size_t i = 0; i + 1 < n; ++i)
    cylinder += 0.5 * (sel.cuts[i].circumference + sel.cuts[i + 1].circumference) *
                (skel[i + 1] - skel[i]).norm();
  q.roi_area_ratio = cylinder > 0 ? roi_area / cylinder : 0;

  if (index.closed) {
    q.skeleton_outside = 0;
    for (std::size_t i = 0; i + 1 < n; ++i)
      if (!inside_closed(index, 0.5 * (skel[i] + skel[i + 1]))) ++q.skeleton_outside;
  }
  const double end_c = std::max(sel.cuts.front().circumference, sel.cuts.back().circumference);
  for (const auto& c : sel.cuts)
    if (end_c > 0) q.max_cut_ratio = std::max(q.max_cut_ratio, c.circumference / end_c);
  for (std::size_t i = 1; i + 1 < n; ++i)
    q.max_turn_deg =
        std::max(q.max_turn_deg, angle_deg(skel[i] - skel[i - 1], skel[i + 1] - skel[i]));
  q.end_obliqueness = {cut_obliqueness(sel.planes.front(), sel.cuts.front()),
                       cut_obliqueness(sel.planes.back(), sel.cuts.back())};
  return q;
}

std::vector<std::string> quality_warnings(const Selection& selection, const QualityLimits& limits) {
  const Quality& q = selection.quality;
  std::vector<std::string> out;
  char text[300];
  if (q.far_fraction > limits.warn_far_fraction) {
    std::snprintf(text, sizeof text,
                  "%d ROI vertices (%.0f%%) lie farther than %.0f cut radii from the skeleton: "
                  "the region may hold more than the limb (a branch, or a part beyond an end "
                  "cut that does not cross the limb)",
                  q.far_vertices, 100 * q.far_fraction, limits.far_radii);
    out.push_back(text);
  }
  if (q.roi_area_ratio > limits.warn_area_ratio) {
    std::snprintf(text, sizeof text,
                  "the ROI's area is %.1f times the side of the cylinder its cuts describe: it "
                  "may hold more than the limb",
                  q.roi_area_ratio);
    out.push_back(text);
  }
  if (q.skeleton_outside > 0) {
    std::snprintf(text, sizeof text, "%d skeleton segments run outside the mesh",
                  q.skeleton_outside);
    out.push_back(text);
  }
  if (q.max_cut_ratio > limits.warn_cut_ratio) {
    std::snprintf(text, sizeof text,
                  "a cut is %.1f times as long as the longer end cut: the planes may cross a "
                  "wider part than the limb",
                  q.max_cut_ratio);
    out.push_back(text);
  }
  if (q.max_turn_deg > limits.warn_turn_deg) {
    std::snprintf(text, sizeof text, "the skeleton turns back on itself (by %.0f degrees)",
                  q.max_turn_deg);
    out.push_back(text);
  }
  return out;
}

std::vector<std::string> all_warnings(const Selection& selection) {
  std::vector<std::string> out = selection.warnings;
  for (auto& w : quality_warnings(selection)) out.push_back(std::move(w));
  return out;
}

Status refuse_if_not_one_limb(const Selection& selection, const QualityLimits& limits) {
  const Quality& q = selection.quality;
  if (selection.mode != SelectionMode::kTwoStrokes || q.far_fraction <= limits.refuse_far_fraction)
    return ok_status();
  char text[500];
  std::snprintf(text, sizeof text,
                "the region between the strokes' cuts is not one limb: %.0f%% of it (%zu "
                "vertices) lies farther than %.0f cut radii from the skeleton, and its area is "
                "%.1f times that of the cylinder its cuts describe; the strokes may lie on "
                "different limbs, or an end cut may not cross its limb: draw both strokes "
                "across the same limb, with no branch between them",
                100 * q.far_fraction, selection.roi.vertices.size(), limits.far_radii,
                q.roi_area_ratio);
  return make_error("strokes_on_different_limbs", text);
}

}  // namespace sketchbone::selection
