// cross_stroke: the stroke a person would draw across a limb, for writing session files.
// It cuts the mesh with a plane through a point near the surface, keeps the part of that
// cut which the camera sees, and prints its pixels as a session-file stroke.
//
//   cross_stroke MESH_OR_BUILTIN --eye x y z --target x y z --point x y z --normal x y z
//                [--up x y z] [--fov 40] [--size 1024 768] [--step 6]

#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "core/shapes.h"
#include "selection/plane_cut.h"

using Eigen::Vector3d;
namespace sel = sketchbone::selection;

int main(int argc, char** argv) {
  CLI::App app{"cross_stroke: print the visible part of a plane's cut as pixels"};
  std::string mesh_arg;
  std::vector<double> eye, target, point, normal, up{0, 1, 0}, size{1024, 768};
  double fov = 40, step_px = 6;
  int faces = 20000;
  app.add_option("mesh", mesh_arg, "a mesh file, or builtin:NAME")->required();
  app.add_option("--eye", eye)->expected(3)->required();
  app.add_option("--target", target)->expected(3)->required();
  app.add_option("--point", point, "a point on or near the surface")->expected(3)->required();
  app.add_option("--normal", normal, "the cutting plane's normal")->expected(3)->required();
  app.add_option("--up", up)->expected(3);
  app.add_option("--fov", fov);
  app.add_option("--size", size)->expected(2);
  app.add_option("--faces", faces, "face count of a builtin shape");
  app.add_option("--step", step_px, "pixels between printed points");
  CLI11_PARSE(app, argc, argv);

  sketchbone::Mesh mesh;
  if (mesh_arg.rfind("builtin:", 0) == 0) {
    auto shape = sketchbone::make_builtin(mesh_arg.substr(8), {faces});
    if (!shape.ok()) return std::fprintf(stderr, "%s\n", shape.error().message.c_str()), 1;
    mesh = std::move(shape->mesh);
  } else {
    auto loaded = sketchbone::load_mesh(mesh_arg);
    if (!loaded.ok()) return std::fprintf(stderr, "%s\n", loaded.error().message.c_str()), 1;
    mesh = std::move(loaded->mesh);
  }
  auto index = sketchbone::index_mesh(mesh);
  if (!index.ok()) return 1;
  sketchbone::Camera cam;
  cam.eye = Vector3d(eye[0], eye[1], eye[2]);
  cam.target = Vector3d(target[0], target[1], target[2]);
  cam.up = Vector3d(up[0], up[1], up[2]);
  cam.fov_y_deg = fov;
  cam.width = static_cast<int>(size[0]);
  cam.height = static_cast<int>(size[1]);
  const Vector3d p(point[0], point[1], point[2]);
  // The surface point the camera sees at p's pixel.
  auto px = sketchbone::project_to_pixel(cam, p);
  if (!px) return std::fprintf(stderr, "the point is behind the camera\n"), 1;
  auto hit = index->caster.intersect(sketchbone::pixel_ray(cam, *px));
  if (!hit) return std::fprintf(stderr, "the point's pixel misses the mesh\n"), 1;
  const sel::Plane plane{hit->point, Vector3d(normal[0], normal[1], normal[2]).normalized()};
  auto cut = sel::cut_mesh(mesh, plane, hit->face, hit->point);
  if (!cut.ok()) return std::fprintf(stderr, "%s\n", cut.error().message.c_str()), 1;
  // Visible points of the cut, the longest cyclic run.
  const auto& poly = cut->polygon;
  const int n = static_cast<int>(poly.size());
  std::vector<char> vis(n);
  std::vector<Eigen::Vector2d> pix(n);
  for (int i = 0; i < n; ++i) {
    auto q = sketchbone::project_to_pixel(cam, poly[i]);
    if (!q) continue;
    pix[i] = *q;
    auto h = index->caster.intersect(sketchbone::pixel_ray(cam, *q));
    vis[i] = h && (h->point - poly[i]).norm() < 2 * index->mean_edge;
  }
  int best = -1, best_len = 0;
  for (int s = 0; s < n; ++s) {
    if (!vis[s] || vis[(s + n - 1) % n]) continue;
    int len = 0;
    while (len < n && vis[(s + len) % n]) ++len;
    if (len > best_len) best_len = len, best = s;
  }
  if (best < 0) return std::fprintf(stderr, "no part of the cut is visible\n"), 1;
  std::printf("[");
  Eigen::Vector2d last(-1e9, -1e9);
  bool first = true;
  for (int k = 0; k < best_len; ++k) {
    const auto& q = pix[(best + k) % n];
    if ((q - last).norm() < step_px && k + 1 < best_len) continue;
    std::printf("%s[%.1f, %.1f]", first ? "" : ", ", q.x(), q.y());
    first = false;
    last = q;
  }
  std::printf("]\n");
  std::fprintf(stderr, "cut: %zu points, circumference %.4f, centroid %.4f %.4f %.4f\n",
               poly.size(), cut->circumference, cut->centroid.x(), cut->centroid.y(),
               cut->centroid.z());
  return 0;
}
