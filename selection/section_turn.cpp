#include "selection/section_turn.h"

#include <algorithm>
#include <cmath>

#include "core/numeric.h"
#include "core/pca.h"
#include "selection/plane_cut.h"

namespace sketchbone::selection {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::optional<Vector3d> arc_plane_normal(const std::vector<Vector3d>& points, double mean_edge) {
  if (points.size() < 6) return std::nullopt;
  const Pca pca = principal_components(points);
  // An arc bends out of its chord: with none (a straight stroke), no plane.
  if (pca.values[1] < 1e-4 * pca.values[0] || std::sqrt(pca.values[0]) < 0.25 * mean_edge)
    return std::nullopt;
  return pca.axes[2];
}

std::optional<Vector2d> outline_near(const MeshIndex& index, const Camera& camera,
                                     const Vector2d& from, const Vector2d& dir, int reach_px) {
  auto hit_at = [&](const Vector2d& p) { return index.caster.intersect(pixel_ray(camera, p)); };
  const auto start = hit_at(from);
  if (!start) {  // off the mesh: back along the way to the first pixel on it
    for (int k = 1; k <= reach_px; ++k)
      if (hit_at(from - k * dir)) return from - k * dir;
    return std::nullopt;
  }
  // On it: on along the way until the surface ends, or jumps to another part behind.
  const double footprint = (start->point - camera.eye).norm() * 2 *
                           std::tan(0.5 * camera.fov_y_deg * kDeg) / camera.height;
  Vector2d last = from;
  Vector3d last_point = start->point;
  for (int k = 1; k <= reach_px; ++k) {
    const Vector2d p = from + k * dir;
    const auto h = hit_at(p);
    if (!h || (h->point - last_point).norm() > 4 * footprint + 2 * index.mean_edge) return last;
    last = p;
    last_point = h->point;
  }
  return last;
}

std::optional<RayHit> near_silhouette(const MeshIndex& index, const Camera& camera,
                                      const Vector2d& pen, const Vector2d& pen_dir,
                                      const SectionTurnOptions& options) {
  // (On a coarse mesh the last facet before the outline can still face the eye by 60°:
  // hence the outline ahead as well as the normal.)
  const Ray ray = pixel_ray(camera, pen);
  const auto hit = index.caster.intersect(ray);
  if (!hit) return std::nullopt;
  Vector3d n = interpolated_normal(*index.mesh, hit->face, hit->barycentric);
  if (n.dot(ray.direction) > 0) n = -n;  // a back face (through a hole): its other side
  if (-n.dot(ray.direction) > options.facing &&
      (*outline_near(index, camera, pen, pen_dir, options.outline_px + 1) - pen).norm() >
          options.outline_px)
    return std::nullopt;
  return hit;
}

Result<SectionTurn> start_section_turn(const MeshIndex& index, const Camera& camera,
                                       const Vector2d& pen, const RayHit& hit,
                                       const std::vector<Vector3d>& drawn,
                                       const SectionTurnOptions& options) {
  auto too_little = [] {
    return make_error("too_little_drawn", "the stroke does not yet say which way it goes round");
  };
  // The cross-section the stroke runs round: the plane its arc lies in, whose normal is the
  // limb's axis, and the limb's cut by that plane through the pen, whose centroid is the
  // pivot. Both stay fixed while it turns: a turn about the plane's normal keeps the plane,
  // so the section under the pen comes round with it.
  const auto normal = arc_plane_normal(drawn, index.mean_edge);
  if (!normal) return too_little();
  SectionTurn turn;
  turn.axis = *normal;
  CutOptions limits;
  limits.max_circumference = 200 * index.mean_edge;
  const Mesh& mesh = *index.mesh;
  const auto cut = cut_mesh(mesh, {hit.point, turn.axis}, hit.face, hit.point, limits);
  if (!cut.ok() || !cut->closed || cut->polygon.size() < 8)
    return make_error("no_section",
                      "no turn: the limb's section under the pen does not close round it");
  // Followed by the middles of its segments, each inside a face: a ray to a crossing on an
  // edge can slip between the faces. A middle is seen where the ray to it meets its face.
  const int n = static_cast<int>(cut->polygon.size());
  for (int i = 0; i < n; ++i) {
    const auto a = cut->crossed[i], b = cut->crossed[(i + 1) % n];
    auto face = mesh.face_handle(a);
    if (face != mesh.face_handle(b) && face != mesh.opposite_face_handle(b))
      face = mesh.opposite_face_handle(a);
    turn.loop.push_back(0.5 * (cut->polygon[i] + cut->polygon[(i + 1) % n]));
    turn.faces.push_back(face);
  }
  turn.pivot = cut->centroid;
  double radius = 0;
  for (const auto& p : turn.loop) radius = std::max(radius, (p - turn.pivot).norm());
  turn.reach = radius + index.mean_edge;
  turn.clearance = std::max(0.3 * radius, 2 * index.mean_edge);
  auto nearest = [&](const Vector3d& p) {
    int best = 0;
    for (int i = 1; i < n; ++i)
      if ((turn.loop[i] - p).squaredNorm() < (turn.loop[best] - p).squaredNorm()) best = i;
    return best;
  };
  // The way on round the loop is the way the pen went: from a point drawn a little before.
  turn.at = nearest(hit.point);
  std::size_t back = drawn.size() - 1;
  while (back > 0 && (drawn[back] - hit.point).norm() < 0.5 * radius) --back;
  const int from = nearest(drawn[back]);
  const int ahead = (turn.at - from + n) % n;
  if (ahead == 0) return too_little();
  turn.step = ahead <= n / 2 ? 1 : -1;
  // Turned so that the loop ahead of the pen comes round towards it: seen from the camera,
  // the mesh turns about the axis, and its point at the pen moves back along the way drawn.
  const Vector3d on = turn.loop[(turn.at + turn.step + n) % n] - turn.loop[turn.at];
  const Vector3d moves = turn.axis.cross(turn.loop[turn.at] - turn.pivot);
  if (moves.norm() < 1e-12 || on.norm() < 1e-12) return too_little();
  if (std::abs(turn.axis.dot(pixel_ray(camera, pen).direction)) > 0.98)
    return make_error("no_section", "no turn: the limb points at the eye");
  if (moves.dot(on) > 0) turn.axis = -turn.axis;
  // The point nearest the pen may lie just past the silhouette: from the last one before
  // it that the view shows.
  for (int k = 0; k < n / 4 && !section_point_shown(index, turn, camera, turn.at, options); ++k)
    turn.at = (turn.at - turn.step + n) % n;
  turn.pen = pen;
  return turn;
}

std::optional<Vector2d> section_point_shown(const MeshIndex& index, const SectionTurn& turn,
                                            const Camera& camera, int i,
                                            const SectionTurnOptions& options) {
  // Its own face is the first thing the ray through its pixel meets, and not seen edge-on
  // (where rays graze).
  const auto px = project_to_pixel(camera, turn.loop[i]);
  if (!px) return std::nullopt;
  const Ray ray = pixel_ray(camera, *px);
  const auto hit = index.caster.intersect(ray);
  if (!hit || hit->face != turn.faces[i] ||
      std::abs(to_eigen(index.mesh->normal(hit->face)).dot(ray.direction)) < options.grazing)
    return std::nullopt;
  return px;
}

namespace {

// How far on round the section the view shows it from the pen's point. @return that point
// and where it is seen, or nothing when the pen's own point is lost from view
std::optional<std::pair<int, Vector2d>> follow_section(const MeshIndex& index,
                                                       const SectionTurn& turn,
                                                       const Camera& camera,
                                                       const SectionTurnOptions& options) {
  const int n = static_cast<int>(turn.loop.size());
  // On as far as it is seen. (Not over a hidden point to one seen beyond it: the stroke
  // would be bridged across whatever hides it.)
  int at = turn.at, moved = 0;
  std::optional<Vector2d> px;
  for (; moved < n; ++moved) {
    const int next = (at + turn.step + n) % n;
    const auto next_px = section_point_shown(index, turn, camera, next, options);
    if (!next_px) break;
    at = next;
    px = next_px;
  }
  if (moved == 0) px = section_point_shown(index, turn, camera, at, options);
  if (!px) return std::nullopt;  // the pen's own point lost, and none on from it seen
  return std::pair(at, *px);
}

}  // namespace

std::optional<SectionTurnStep> step_section_turn(const MeshIndex& index, SectionTurn& turn,
                                                 const Camera& camera, double dt,
                                                 const SectionTurnOptions& options) {
  const double step_deg = options.speed_deg_s * dt;
  Camera turned = turned_about(camera, turn.pivot,
                               Eigen::Quaterniond(Eigen::AngleAxisd(-step_deg * kDeg, turn.axis)));
  // Seen along the section's plane: then the plane is seen edge-on, and the stroke's points
  // between the pen's (where the stroke is bridged from view to view) stay in it. The view
  // tilts to it at the speed it turns.
  const Vector3d forward = (turned.target - turned.eye).normalized();
  const double out_of_plane = std::asin(std::clamp(forward.dot(turn.axis), -1.0, 1.0));
  const double tilt = std::copysign(
      std::max(0.0, std::abs(out_of_plane) - options.tilt_kept_deg * kDeg), out_of_plane);
  if (const Vector3d across = forward.cross(turn.axis); across.norm() > 1e-9)
    turned = turned_about(
        turned, turn.pivot,
        Eigen::Quaterniond(Eigen::AngleAxisd(
            -std::copysign(std::min(std::abs(tilt), step_deg * kDeg), tilt), across.normalized())));
  // What lies in front of the section (another leg, the body) is cut away; where something
  // nearer still hides the pen (a trunk hanging by the leg), all that lies in front of it.
  const std::pair<Vector3d, double> clips[] = {{turn.pivot, turn.reach},
                                               {turn.loop[turn.at], turn.clearance}};
  std::optional<std::pair<int, Vector2d>> next;
  for (const auto& [from, clear_of] : clips) {
    turned.near_clip = std::max(0.0, view_depth(turned, from) - clear_of);
    if ((next = follow_section(index, turn, turned, options))) break;
  }
  turn.stalled_deg = next && next->first == turn.at ? turn.stalled_deg + step_deg : 0;
  if (!next || turn.stalled_deg > options.stall_deg) return std::nullopt;
  return SectionTurnStep{turned, next->first, next->second};
}

}  // namespace sketchbone::selection
