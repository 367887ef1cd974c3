#include "selection/limb_section.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/numeric.h"

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

struct Trial {
  Vector3d normal;
  Cut cut;
  double obliqueness = 0;
};

std::optional<Trial> try_normal(const Mesh& mesh, const SurfacePoint& p, const Vector3d& normal,
                                const CutOptions& cut_options, double max_obliqueness) {
  const Plane plane{p.point, normal};
  auto cut = cut_mesh(mesh, plane, p.face, p.point, cut_options);
  if (!cut.ok() || !cut->closed) return std::nullopt;
  const double obliqueness = cut_obliqueness(plane, *cut);
  if (obliqueness > max_obliqueness) return std::nullopt;
  return Trial{normal, std::move(cut).value(), obliqueness};
}

}  // namespace

Result<LimbSection> limb_section_at(const Mesh& mesh, const SurfacePoint& p,
                                    const LimbSectionOptions& options) {
  CutOptions cut_options;
  if (options.max_circumference > 0) {
    cut_options.max_circumference = options.max_circumference;
  } else {
    OpenMesh::Vec3d lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (auto v : mesh.vertices()) {
      lo.minimize(mesh.point(v));
      hi.maximize(mesh.point(v));
    }
    cut_options.max_circumference = std::numbers::pi * (hi - lo).norm();
  }
  // Directions over the hemisphere (a plane's normal and its opposite are one plane).
  std::optional<Trial> best;
  auto consider = [&](const Vector3d& n) {
    auto t = try_normal(mesh, p, n.normalized(), cut_options, options.max_obliqueness);
    if (t && (!best || t->cut.circumference < best->cut.circumference)) best = std::move(t);
  };
  const int count = std::max(options.directions, 8);
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1 - (i + 0.5) / count;  // (0, 1]: the upper hemisphere
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    consider(Vector3d(r * std::cos(golden * i), r * std::sin(golden * i), z));
  }
  if (!best)
    return make_error("no_cut",
                      "no plane through the point closes around a limb there (the surface is "
                      "flat or open about it)");
  // The sweep found which loop around which limb; its orientation is found naturally. On
  // a tube or a cone, the limb's axis is the direction the surface normals along its
  // cross-section least lean into (a cone's all lean by its half-angle; those of a tilted
  // cut, more on one side): the eigenvector of least weight of the normals' second moment
  // along the cut. The plane turns to it and is cut again until it stops turning (the
  // shortest cut alone would tilt toward a cone's narrow end).
  for (int it = 0; it < options.natural_steps; ++it) {
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
    const Cut& c = best->cut;
    for (std::size_t i = 0; i < c.segment_normals.size() && i < c.segment_lengths.size(); ++i)
      moment += c.segment_lengths[i] * c.segment_normals[i] * c.segment_normals[i].transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(moment);
    Vector3d axis = eig.eigenvectors().col(0);
    if (axis.dot(best->normal) < 0) axis = -axis;
    const double turn = std::acos(std::clamp(axis.dot(best->normal), -1.0, 1.0));
    auto next = try_normal(mesh, p, axis, cut_options,
                           std::max(options.max_obliqueness, options.natural_max_obliqueness));
    if (!next) break;
    best = std::move(next);
    if (turn < 0.02 * kDeg) break;
  }
  LimbSection out;
  out.plane = Plane{p.point, best->normal};
  out.cut = std::move(best->cut);
  out.obliqueness = best->obliqueness;
  out.radius = out.cut.circumference / (2 * std::numbers::pi);
  return out;
}

}  // namespace sketchbone::selection

namespace sketchbone::selection {

std::vector<Eigen::Vector2d> visible_stroke(const MeshIndex& index, const Camera& camera,
                                            const Cut& cut, double step_px) {
  const auto& poly = cut.polygon;
  const int n = static_cast<int>(poly.size());
  std::vector<char> seen(n, 0);
  std::vector<Eigen::Vector2d> pixels(n, Eigen::Vector2d::Zero());
  // Seen: the surface faces the camera there and the pixel's ray reaches it first. On a
  // thin limb the far side lies within a few edges of the near one, so the tolerance is a
  // fraction of the cut's own radius as well.
  const double radius = cut.circumference / (2 * std::numbers::pi);
  const double tol = std::min(2 * index.mean_edge, 0.2 * radius);
  for (int i = 0; i < n; ++i) {
    auto q = project_to_pixel(camera, poly[i]);
    if (!q) continue;
    pixels[i] = *q;
    const Eigen::Vector3d to_eye = camera.orthographic()
                                       ? Eigen::Vector3d(-camera_frame(camera).forward)
                                       : Eigen::Vector3d(camera.eye - poly[i]);
    const bool facing =
        i >= static_cast<int>(cut.point_normals.size()) || cut.point_normals[i].dot(to_eye) > 0;
    if (!facing) continue;
    auto hit = index.caster.intersect(pixel_ray(camera, *q));
    seen[i] = hit && (hit->point - poly[i]).norm() < tol;
  }
  // The longest run of seen points (cyclic when the cut is closed).
  int best = -1, best_length = 0;
  for (int s = 0; s < n; ++s) {
    const bool starts = seen[s] && (s == 0 ? !cut.closed || !seen[n - 1] : !seen[s - 1]);
    if (!starts) continue;
    int length = 0;
    while (length < n && seen[(s + length) % n] && (cut.closed || s + length < n)) ++length;
    if (length > best_length) best_length = length, best = s;
  }
  if (best < 0 && n > 0 && seen[0]) best = 0, best_length = n;  // seen all round
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < best_length; ++k) {
    const Eigen::Vector2d& q = pixels[(best + k) % n];
    if (!out.empty() && (q - out.back()).norm() < step_px && k + 1 < best_length) continue;
    out.push_back(q);
  }
  return out;
}

Result<PixelPick> pick_pixel(const MeshIndex& index, const Camera& camera,
                             const Eigen::Vector2d& pixel, const LimbSectionOptions& options,
                             double step_px) {
  auto hit = index.caster.intersect(pixel_ray(camera, pixel));
  if (!hit) return make_error("pixel_misses_mesh", "the pixel's ray misses the mesh");
  PixelPick out;
  out.surface = surface_point(*index.mesh, hit->face, hit->point);
  out.distance = hit->distance;
  auto section = limb_section_at(*index.mesh, out.surface, options);
  if (section.ok()) {
    out.stroke = visible_stroke(index, camera, section->cut, step_px);
    out.section = std::move(section).value();
  } else {
    out.section_error = section.error().message;
  }
  return out;
}

}  // namespace sketchbone::selection
