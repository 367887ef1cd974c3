#include "selection/limb_section.h"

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
  // Local search: turn the best normal about two axes orthogonal to it, halving the step.
  double step = options.refine_start_deg * kDeg;
  for (int s = 0; s < options.refine_steps; ++s, step /= 2) {
    bool moved = true;
    for (int round = 0; moved && round < 16; ++round) {
      moved = false;
      const Vector3d n = best->normal;
      const Vector3d a = n.unitOrthogonal(), b = n.cross(a);
      const double before = best->cut.circumference;
      for (const Vector3d& axis : {a, b, Vector3d(-a), Vector3d(-b)})
        consider(std::cos(step) * n + std::sin(step) * axis);
      moved = best->cut.circumference < before * (1 - 1e-9);
    }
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
  for (int i = 0; i < n; ++i) {
    auto q = project_to_pixel(camera, poly[i]);
    if (!q) continue;
    pixels[i] = *q;
    auto hit = index.caster.intersect(pixel_ray(camera, *q));
    seen[i] = hit && (hit->point - poly[i]).norm() < 2 * index.mean_edge;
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
  if (!hit)
    return make_error("pixel_misses_mesh", "the pixel's ray misses the mesh");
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
