#include "selection/end_planes.h"

#include <cstdio>

#include <cmath>

#include "core/numeric.h"
#include "core/pca.h"
#include "selection/limb_section.h"

namespace sketchbone::selection {

Result<EndPlaneMethod> parse_end_plane_method(const std::string& name) {
  if (name == "regression") return EndPlaneMethod::kRegression;
  if (name == "axis") return EndPlaneMethod::kAxis;
  return make_error("invalid_step",
                    "end_planes must be \"regression\" or \"axis\", not \"" + name + "\"");
}

std::string end_plane_method_name(EndPlaneMethod method) {
  return method == EndPlaneMethod::kAxis ? "axis" : "regression";
}

using Eigen::Vector3d;

namespace {

Pca principal_components(const SurfaceStroke& stroke) {
  std::vector<Vector3d> points;
  points.reserve(stroke.points.size());
  for (const auto& p : stroke.points) points.push_back(p.point);
  return sketchbone::principal_components(points);
}

// The stroke point nearest the plane, preferring the middle of the stroke: the cut goes
// through it.
const SurfacePoint& anchor_for(const SurfaceStroke& stroke, const Plane& plane) {
  const std::size_t n = stroke.points.size();
  std::size_t best = n / 2;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double middle = std::abs(static_cast<double>(i) / (n - 1) - 0.5);
    const double score =
        std::abs(plane.signed_distance(stroke.points[i].point)) + 1e-3 * middle * stroke.length;
    if (score < best_score) {
      best_score = score;
      best = i;
    }
  }
  return stroke.points[best];
}

}  // namespace

namespace {

// True when the plane is the viewing plane of a straight screen stroke: it contains the
// eye (perspective) or the view direction (orthographic).
bool is_view_plane(const Plane& plane, const Camera& camera, double sine) {
  if (camera.orthographic()) {
    return std::abs(plane.normal.dot(camera_frame(camera).forward)) < sine;
  }
  const double dist = (camera.eye - plane.point).norm();
  return dist > 0 && std::abs(plane.signed_distance(camera.eye)) < sine * dist;
}

// §5.3's "minor adjustments to the first component's direction": the rotation about the
// stroke's main direction was chosen by the sweep; here a second rotation, about the
// in-plane axis orthogonal to it, follows the natural criterion (the turn after which the
// plane contains the surface normals along its cut) for a few steps. The axis stays within
// max_axis_tilt_deg of the stroke's main direction and a step that lengthens the cut is
// refused (the natural turn is local: it could lead onto a larger loop). On a tube the
// natural turn equals the tilt, so this reaches the cross-section in a step or two.
void refine_naturally(const Mesh& mesh, const SurfaceStroke& stroke, const EndPlaneOptions& options,
                      const Vector3d& stroke_axis, EndPlane& e) {
  const double max_tilt = options.max_axis_tilt_deg * kDeg;
  for (int it = 0; it < options.refine_iterations; ++it) {
    Vector3d u = stroke_axis - stroke_axis.dot(e.plane.normal) * e.plane.normal;
    if (u.norm() < 1e-9) return;
    u.normalize();
    const Vector3d v = e.plane.normal.cross(u);
    const double delta = natural_rotation(e.plane, e.cut, v);
    const Vector3d n =
        (std::cos(delta) * e.plane.normal + std::sin(delta) * v.cross(e.plane.normal)).normalized();
    if (std::abs(n.dot(stroke_axis)) > std::sin(max_tilt)) return;
    const Plane plane{e.plane.point, n};
    const SurfacePoint& anchor = anchor_for(stroke, plane);
    auto cut = cut_mesh(mesh, plane, anchor.face, anchor.point, options.cut);
    if (!cut.ok() || !cut->closed || cut->circumference > 1.05 * e.cut.circumference) return;
    e.plane = plane;
    e.anchor = anchor;
    e.cut = std::move(cut).value();
    if (std::abs(delta) < 1e-4) return;
  }
}

}  // namespace

namespace {

Result<EndPlane> end_plane_of(const Mesh& mesh, const SurfaceStroke& stroke,
                              const EndPlaneOptions& options, const Camera* camera);

}  // namespace

Result<EndPlane> end_plane_from_stroke(const Mesh& mesh, const SurfaceStroke& stroke,
                                       const EndPlaneOptions& options, const Camera* camera) {
  auto end = end_plane_of(mesh, stroke, options, camera);
  if (!end.ok()) return end;
  end->obliqueness = cut_obliqueness(end->plane, end->cut);
  // The stroke against the cut it marks, not against the mesh's edges: a thin limb of a
  // coarse mesh is only a few edges round.
  const double circumference = end->cut.circumference;
  if (stroke.length < options.min_cut_cover * circumference) {
    char text[400];
    const int n = std::snprintf(
        text, sizeof text,
        "the stroke covers %.0f%% of the cut it marks (%.4g of %.4g units; at least %.0f%%, "
        "%.4g units, needed): draw it across the limb, from one side of its outline to the "
        "other",
        100 * stroke.length / circumference, stroke.length, circumference,
        100 * options.min_cut_cover, options.min_cut_cover * circumference);
    if (stroke.length < 0.05 * circumference && n > 0 && n < static_cast<int>(sizeof text))
      std::snprintf(text + n, sizeof text - n,
                    " (a loop %.0f times as long as the stroke: if the limb is thinner than "
                    "that, the stroke's plane missed it and cut a larger part)",
                    circumference / std::max(stroke.length, 1e-300));
    return make_error("stroke_too_short", text);
  }
  return end;
}

namespace {

// No plane through the stroke crosses the limb: the limb's own cross-section through the
// stroke's middle point (selection/limb_section.h), when there is one.
Result<EndPlane> across_the_limb(const Mesh& mesh, const SurfaceStroke& stroke,
                                 const EndPlaneOptions& options) {
  const SurfacePoint& middle = stroke.points[stroke.points.size() / 2];
  LimbSectionOptions section_options;
  section_options.natural_max_obliqueness = options.max_obliqueness;
  auto section = limb_section_at(mesh, middle, section_options);
  if (!section.ok())
    return make_error("end_cut_not_across",
                      "no plane through the stroke closes around the limb and crosses it (each "
                      "grazes the surface): draw the stroke across the limb, from one side of "
                      "its outline to the other");
  EndPlane out;
  out.plane = section->plane;
  out.anchor = middle;
  out.cut = std::move(section->cut);
  out.grazed = true;
  out.warnings.push_back(
      "every plane through an end stroke grazed the limb instead of crossing it; the limb's "
      "cross-section through the stroke's middle was used");
  return out;
}

Result<EndPlane> end_plane_of(const Mesh& mesh, const SurfaceStroke& stroke,
                              const EndPlaneOptions& options, const Camera* camera) {
  if (stroke.points.size() < 3)
    return make_error("stroke_too_short",
                      "an end stroke needs at least three points on the surface");
  const Pca pca = principal_components(stroke);
  EndPlane out;
  const bool planar = pca.values[0] > 0 && pca.values[1] / pca.values[0] >= options.min_planarity;
  const bool view_plane = camera && is_view_plane(Plane{pca.centroid, pca.axes[2].normalized()},
                                                  *camera, options.view_plane_sine);
  if (options.method == EndPlaneMethod::kRegression && planar && !view_plane) {
    out.plane = Plane{pca.centroid, pca.axes[2].normalized()};
    out.anchor = anchor_for(stroke, out.plane);
    auto cut = cut_mesh(mesh, out.plane, out.anchor.face, out.anchor.point, options.cut);
    if (!cut.ok())
      return make_error("no_cut", "the plane of the stroke does not cut the mesh at the stroke: " +
                                      cut.error().message);
    const double obliqueness = cut_obliqueness(out.plane, *cut);
    if (obliqueness <= options.max_obliqueness) {
      out.cut = std::move(cut).value();
      return out;
    }
    // The stroke's plane grazes the limb (a stroke bent along the surface rather than
    // round it): the rotations about its main direction are tried instead.
    char text[240];
    std::snprintf(text, sizeof text,
                  "the stroke's regression plane grazed the limb (its cut ran along the "
                  "surface, obliqueness %.2f > %.2f), so its plane was found as a rotation "
                  "about the stroke (axis method)",
                  obliqueness, options.max_obliqueness);
    out.notes.push_back(text);
  } else if (options.method == EndPlaneMethod::kRegression) {
    out.notes.push_back(
        "an end stroke's regression plane said nothing about depth (a straight stroke), so "
        "its plane was found as a rotation about the stroke (axis method)");
  }
  out.fell_back = options.method == EndPlaneMethod::kRegression;
  // Axis method (§5.3): the plane contains the first principal component through the
  // centroid; its rotation about it, starting from the regression plane, is the one whose
  // cut is shortest and most "natural" (contains the surface normals along it).
  const Vector3d axis = pca.axes[0].normalized();
  Vector3d e3 = pca.axes[2] - pca.axes[2].dot(axis) * axis;
  if (!planar || e3.norm() < 1e-12) {
    // A straight stroke: start from the plane that contains the surface normal.
    Vector3d nrm = Vector3d::Zero();
    for (const auto& p : stroke.points) nrm += p.normal;
    e3 = axis.cross(nrm);
  }
  e3.normalize();
  const Vector3d e2 = axis.cross(e3);
  struct Try {
    Plane plane;
    SurfacePoint anchor;
    Cut cut;
    double natural;  // the natural rotation about the axis
  };
  std::vector<Try> tries;
  const double deg = kDeg;
  for (double a = -options.axis_range_deg; a <= options.axis_range_deg + 1e-9;
       a += options.axis_step_deg) {
    const Plane plane{pca.centroid, (std::cos(a * deg) * e3 + std::sin(a * deg) * e2).normalized()};
    const SurfacePoint& anchor = anchor_for(stroke, plane);
    auto cut = cut_mesh(mesh, plane, anchor.face, anchor.point, options.cut);
    if (!cut.ok() || !cut->closed) continue;
    // A rotation far from the surface normal cuts a small cap off the surface: short, but
    // not across the limb.
    if (cut_obliqueness(plane, *cut) > options.max_obliqueness) continue;
    const double natural = natural_rotation(plane, *cut, axis);
    tries.push_back({plane, anchor, std::move(cut).value(), natural});
  }
  if (tries.empty()) return across_the_limb(mesh, stroke, options);
  double min_c = std::numeric_limits<double>::infinity();
  for (const auto& t : tries) min_c = std::min(min_c, t.cut.circumference);
  std::size_t best = 0;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < tries.size(); ++i) {
    const double score = tries[i].cut.circumference / min_c - 1 + 0.5 * std::abs(tries[i].natural);
    if (score < best_score) {
      best_score = score;
      best = i;
    }
  }
  out.plane = tries[best].plane;
  out.anchor = tries[best].anchor;
  out.cut = std::move(tries[best].cut);
  std::pair<Plane, Cut> before{out.plane, out.cut};
  refine_naturally(mesh, stroke, options, axis, out);
  if (out.plane.normal != before.first.normal) out.unrefined = std::move(before);
  return out;
}

}  // namespace

}  // namespace sketchbone::selection
