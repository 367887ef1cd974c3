// cross_stroke: the stroke a person would draw across a limb, for writing session files.
// It cuts the mesh with a plane through the surface point the camera sees at a pixel (or
// at a 3D point's pixel), keeps the part of that cut which the camera sees, and prints its
// pixels as a session-file stroke. Without --normal the plane is the limb's cross-section
// there (selection/limb_section.h).
//
//   cross_stroke MESH_OR_BUILTIN --eye x y z --target x y z (--pixel u v | --point x y z)
//                [--normal x y z] [--up x y z] [--fov 40] [--size 1024 768] [--step 6]

#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "core/shapes.h"
#include "selection/limb_section.h"
#include "selection/plane_cut.h"

using Eigen::Vector3d;
namespace sel = sketchbone::selection;

int main(int argc, char** argv) {
  CLI::App app{"cross_stroke: print the visible part of a plane's cut as pixels"};
  std::string mesh_arg;
  std::vector<double> eye, target, point, pixel, normal, up{0, 1, 0}, size{1024, 768};
  double fov = 40, step_px = 6;
  int faces = 20000;
  app.add_option("mesh", mesh_arg, "a mesh file, or builtin:NAME")->required();
  app.add_option("--eye", eye)->expected(3)->required();
  app.add_option("--target", target)->expected(3)->required();
  auto* point_opt = app.add_option("--point", point, "a point on or near the surface")->expected(3);
  app.add_option("--pixel", pixel, "or the pixel of the surface point the stroke crosses")
      ->expected(2)
      ->excludes(point_opt);
  app.add_option("--normal", normal,
                 "the cutting plane's normal (default: the limb's cross-section there)")
      ->expected(3);
  app.add_option("--up", up)->expected(3);
  app.add_option("--fov", fov);
  app.add_option("--size", size)->expected(2);
  app.add_option("--faces", faces, "face count of a builtin shape");
  app.add_option("--step", step_px, "pixels between printed points");
  CLI11_PARSE(app, argc, argv);
  if (point.empty() && pixel.empty())
    return std::fprintf(stderr, "give the surface point: --point x y z or --pixel u v\n"), 1;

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
  // The surface point: the one the camera sees at --pixel, or at the pixel of --point.
  Eigen::Vector2d px;
  if (!pixel.empty()) {
    px = Eigen::Vector2d(pixel[0], pixel[1]);
  } else {
    auto q = sketchbone::project_to_pixel(cam, Vector3d(point[0], point[1], point[2]));
    if (!q) return std::fprintf(stderr, "the point is behind the camera\n"), 1;
    px = *q;
  }
  auto hit = index->caster.intersect(sketchbone::pixel_ray(cam, px));
  if (!hit) return std::fprintf(stderr, "the pixel misses the mesh\n"), 1;
  // The plane: through that point, normal to --normal, or else the limb's cross-section.
  sel::Plane plane;
  sel::Cut cut;
  if (!normal.empty()) {
    plane = {hit->point, Vector3d(normal[0], normal[1], normal[2]).normalized()};
    auto c = sel::cut_mesh(mesh, plane, hit->face, hit->point);
    if (!c.ok()) return std::fprintf(stderr, "%s\n", c.error().message.c_str()), 1;
    cut = std::move(c).value();
  } else {
    auto section =
        sel::limb_section_at(mesh, sketchbone::surface_point(mesh, hit->face, hit->point));
    if (!section.ok()) return std::fprintf(stderr, "%s\n", section.error().message.c_str()), 1;
    plane = section->plane;
    cut = std::move(section->cut);
  }
  const auto stroke = sel::visible_stroke(*index, cam, cut, step_px);
  if (stroke.empty()) return std::fprintf(stderr, "no part of the cut is visible\n"), 1;
  std::printf("[");
  for (std::size_t k = 0; k < stroke.size(); ++k)
    std::printf("%s[%.1f, %.1f]", k ? ", " : "", stroke[k].x(), stroke[k].y());
  std::printf("]\n");
  std::fprintf(
      stderr,
      "cut: %zu points, circumference %.4f, centroid %.4f %.4f %.4f, normal %.3f %.3f %.3f\n",
      cut.polygon.size(), cut.circumference, cut.centroid.x(), cut.centroid.y(), cut.centroid.z(),
      plane.normal.x(), plane.normal.y(), plane.normal.z());
  return 0;
}
