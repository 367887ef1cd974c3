#pragma once
// Shared test fixtures: procedural shapes with their true axes, cameras looking at them,
// and strokes made by projecting true cross-sections through a camera, as a person who
// draws exactly would.

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "core/shapes.h"
#include "selection/plane_cut.h"
#include "selection/surface_stroke.h"

// Whether this build runs under AddressSanitizer (GCC says so one way, Clang another).
#if defined(__SANITIZE_ADDRESS__)
#define SKETCHBONE_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SKETCHBONE_ASAN 1
#endif
#endif

namespace sketchbone::testing {

#if defined(SKETCHBONE_ASAN)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

using Eigen::Vector2d;
using Eigen::Vector3d;
using selection::ScreenStroke;

/// A fresh folder for one test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // (a parameterised test's names hold '/': one folder, not a folder in a folder that
    // removing the inner one would leave behind)
    std::string name = "sketchbone_" + std::to_string(::getpid()) + "_" +
                       info->test_suite_name() + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  /// Writes a file in the folder. @return its path
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name, std::ios::binary) << text;
    return (path_ / name).string();
  }

 private:
  std::filesystem::path path_;
};

/// The folder of the shared test meshes, or "" when it is absent (tests then skip).
/// The names of the session files in a folder (NAME.json), sorted.
inline std::vector<std::string> session_names(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A device for the tests' BVHs (each test that needs one makes its own).
inline BvhDevice test_device() {
  auto d = BvhDevice::create();
  if (!d.ok()) throw std::runtime_error(d.error().message);
  return std::move(d).value();
}

inline std::string shared_data_dir() {
  const char* env = std::getenv("SKETCHBONE_SHARED_DATA");
  const std::string dir = env ? env : SKETCHBONE_SHARED_DATA_DEFAULT;
  return std::filesystem::is_directory(dir) ? dir : std::string();
}

#define SKETCHBONE_REQUIRE_SHARED_DATA(dir)                                \
  const std::string dir = ::sketchbone::testing::shared_data_dir();        \
  if (dir.empty())                                                         \
  GTEST_SKIP() << "../shared/data is absent: real-mesh test skipped (set " \
                  "SKETCHBONE_SHARED_DATA to the folder of the meshes)"

/// A camera at `distance` from target looking along -view_dir... i.e. placed at
/// target + distance * from_dir.
inline Camera look_at(const Vector3d& target, const Vector3d& from_dir, double distance,
                      const Vector3d& up = Vector3d::UnitY(), double fov = 40) {
  Camera c;
  c.target = target;
  c.eye = target + distance * from_dir.normalized();
  c.up = up;
  c.fov_y_deg = fov;
  c.width = 1024;
  c.height = 768;
  return c;
}

/// A 1024 x 768 camera, 40 degrees high, at eye looking at target, +y up (as a session
/// file's camera written by hand).
inline Camera camera_at(const Vector3d& eye, const Vector3d& target) {
  return look_at(target, eye - target, (eye - target).norm());
}

/// Points of the true circular cross-section of a limb at arc length s.
inline std::vector<Vector3d> cross_section(const Limb& limb, double s, int samples = 720) {
  const Vector3d c = limb.point_at(s), t = limb.tangent_at(s);
  const Vector3d seed = std::abs(t.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d u = t.cross(seed).normalized(), v = t.cross(u);
  const double r = limb.radius_at(s);
  std::vector<Vector3d> pts;
  for (int i = 0; i < samples; ++i) {
    const double a = 2 * std::numbers::pi * i / samples;
    pts.push_back(c + r * (std::cos(a) * u + std::sin(a) * v));
  }
  return pts;
}

/// The visible arc of a 3D loop as a screen stroke: the loop's points whose pixel ray
/// first hits the mesh at that point (within tol), in loop order, the longest visible run.
inline ScreenStroke visible_stroke(const MeshIndex& index, const Camera& camera,
                                   const std::vector<Vector3d>& loop, double tol) {
  const int n = static_cast<int>(loop.size());
  std::vector<char> vis(n, 0);
  std::vector<Vector2d> px(n);
  for (int i = 0; i < n; ++i) {
    auto p = project_to_pixel(camera, loop[i]);
    if (!p) continue;
    px[i] = *p;
    auto hit = index.caster.intersect(pixel_ray(camera, *p));
    vis[i] = hit && (hit->point - loop[i]).norm() < tol;
  }
  // Longest cyclic run of visible points.
  int best_start = -1, best_len = 0;
  for (int start = 0; start < n; ++start) {
    if (!vis[start] || vis[(start + n - 1) % n]) continue;
    int len = 0;
    while (len < n && vis[(start + len) % n]) ++len;
    if (len > best_len) {
      best_len = len;
      best_start = start;
    }
  }
  if (best_start < 0 && vis[0]) {
    best_start = 0;
    best_len = n;
  }
  ScreenStroke stroke;
  for (int k = 0; k < best_len; ++k) stroke.push_back(px[(best_start + k) % n]);
  return stroke;
}

/// The stroke a person draws across a limb at arc length s: its visible cross-section.
inline ScreenStroke cross_stroke(const MeshIndex& index, const Camera& camera, const Limb& limb,
                                 double s) {
  return visible_stroke(index, camera, cross_section(limb, s),
                        0.08 * limb.radius_at(s) + 2 * index.mean_edge);
}

/// The mesh's own loop across a limb: the cut of the plane through `point` orthogonal to
/// `along`, walked from the face the plane crosses nearest the point (among the faces with
/// a corner in `near`, when given). Empty when the plane crosses none.
inline std::vector<Vector3d> loop_across(const Mesh& mesh, const Vector3d& point,
                                         const Vector3d& along, const std::vector<int>& near = {}) {
  const selection::Plane plane{point, along.normalized()};
  std::vector<char> allowed;
  if (!near.empty()) {
    allowed.assign(mesh.n_vertices(), 0);
    for (int v : near) allowed[v] = 1;
  }
  FaceHandle best;
  Vector3d anchor = Vector3d::Zero();
  double nearest = 1e300;
  for (auto f : mesh.faces()) {
    const auto c = face_corners(mesh, f);
    const double d0 = plane.signed_distance(c[0]), d1 = plane.signed_distance(c[1]),
                 d2 = plane.signed_distance(c[2]);
    if (std::min({d0, d1, d2}) > 0 || std::max({d0, d1, d2}) < 0) continue;
    if (!allowed.empty()) {
      bool any = false;
      for (auto v : mesh.fv_range(f)) any |= allowed[v.idx()] != 0;
      if (!any) continue;
    }
    const Vector3d centre = (c[0] + c[1] + c[2]) / 3;
    const Vector3d on = centre - plane.signed_distance(centre) * plane.normal;
    const double d = (on - point).norm();
    if (d < nearest) {
      nearest = d;
      best = f;
      anchor = on;
    }
  }
  if (!best.is_valid()) return {};
  auto cut = selection::cut_mesh(mesh, plane, best, anchor);
  return cut.ok() ? cut->polygon : std::vector<Vector3d>{};
}

/// A stroke across a limb as a person draws it over a coarse mesh: the visible part of the
/// mesh's own loop there, carried on `overshoot_px` past the outline at both ends.
inline ScreenStroke stroke_across_loop(const MeshIndex& index, const Camera& camera,
                                       const std::vector<Vector3d>& loop,
                                       double overshoot_px = 24) {
  ScreenStroke across = visible_stroke(index, camera, loop, 2 * index.mean_edge);
  if (across.size() < 2) return across;
  const Vector2d a = across.front(), b = across.back();
  const Vector2d da = (a - across[1]).normalized(),
                 db = (b - across[across.size() - 2]).normalized();
  for (double d = 2; d <= overshoot_px; d += 2) across.insert(across.begin(), a + d * da);
  for (double d = 2; d <= overshoot_px; d += 2) across.push_back(b + d * db);
  return across;
}

/// A stroke across a limb, stopped just short of its silhouette: where the surface under
/// the pen is `deg` from facing the eye (where the viewer's turn at the silhouette starts).
inline ScreenStroke trimmed_to_silhouette(const MeshIndex& index, const Camera& camera,
                                          ScreenStroke across, double deg = 80) {
  while (across.size() > 2) {
    const auto ray = pixel_ray(camera, across.back());
    const auto hit = index.caster.intersect(ray);
    if (hit &&
        std::abs(interpolated_normal(*index.mesh, hit->face, hit->barycentric).dot(ray.direction)) >
            std::cos(deg * std::numbers::pi / 180))
      break;
    across.pop_back();
  }
  return across;
}

/// The same across a procedural limb at arc length s (its true cross-section).
inline ScreenStroke cross_stroke_to_silhouette(const MeshIndex& index, const Camera& camera,
                                               const Limb& limb, double s, double deg = 80) {
  return trimmed_to_silhouette(index, camera, cross_stroke(index, camera, limb, s), deg);
}

/// A stroke as the viewer records it when the view turns under a pen held still: the
/// first part drawn through `start`, then one pixel (the pen) per view, each view turned
/// `step_deg` further about `axis` through `pivot`.
inline std::vector<selection::StrokeView> turning_stroke(const Camera& start,
                                                         const ScreenStroke& first,
                                                         const Vector3d& pivot,
                                                         const Vector3d& axis, double degrees,
                                                         double step_deg) {
  std::vector<selection::StrokeView> views{{start, first}};
  for (double a = step_deg; a <= degrees + 1e-9; a += step_deg) {
    const Eigen::AngleAxisd turn(a * std::numbers::pi / 180, axis.normalized());
    Camera c = start;
    c.eye = pivot + turn * (start.eye - pivot);
    c.target = pivot + turn * (start.target - pivot);
    c.up = turn * start.up;
    views.push_back({c, {first.back()}});
  }
  return views;
}

/// Angle in degrees between two lines (sign of the direction ignored).
inline double line_angle_deg(const Vector3d& a, const Vector3d& b) {
  const double c = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return std::acos(c) * 180 / std::numbers::pi;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace sketchbone::testing
