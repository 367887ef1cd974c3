// snapshot: draws what a `sketchbone run` produced, as the seed's figures do (surface
// strokes red, cuts green, skeleton blue, ROI tinted), into a PNG, with a small software
// z-buffer renderer. A tool for looking at results without a display.
//
//   snapshot SESSION.json OUT_DIR/report.json OUT.png [--from x y z] [--fit] [--size W H]
//            [--step K] [--mesh POSED.obj [--deform K]]
//
// The mesh and the camera are the session's; --from views from another direction (the
// camera's target kept; --fit frames the ROI instead).

#include <stb_image_write.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/shapes.h"
#include "session/codec.h"

namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;
using sketchbone::Camera;

Vector3d vec3(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

struct Image {
  int w, h;
  std::vector<unsigned char> rgb;
  std::vector<double> depth;
  Image(int width, int height)
      : w(width), h(height), rgb(3 * width * height, 255), depth(width * height, 1e300) {}
  void set(int x, int y, const Vector3d& c) {
    for (int k = 0; k < 3; ++k)
      rgb[3 * (y * w + x) + k] = static_cast<unsigned char>(std::clamp(c[k], 0.0, 1.0) * 255);
  }
};

struct Projected {
  Vector2d px;
  double z;
  bool ok;
};

Projected project(const Camera& cam, const Vector3d& p) {
  auto px = sketchbone::project_to_pixel(cam, p);
  return {px ? *px : Vector2d::Zero(), sketchbone::view_depth(cam, p), px.has_value()};
}

void draw_mesh(Image& img, const Camera& cam, const sketchbone::Mesh& mesh,
               const std::vector<Vector3d>& colors) {
  const auto frame = sketchbone::camera_frame(cam);
  for (auto f : mesh.faces()) {
    Projected p[3];
    Vector3d col[3];
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      p[k] = project(cam, sketchbone::position(mesh, v));
      col[k] = colors[v.idx()];
      ++k;
    }
    if (!p[0].ok || !p[1].ok || !p[2].ok) continue;
    const Vector3d n = sketchbone::to_eigen(mesh.normal(f));
    const double shade = 0.25 + 0.75 * std::abs(n.dot(frame.forward));
    const double x0 = std::min({p[0].px.x(), p[1].px.x(), p[2].px.x()});
    const double x1 = std::max({p[0].px.x(), p[1].px.x(), p[2].px.x()});
    const double y0 = std::min({p[0].px.y(), p[1].px.y(), p[2].px.y()});
    const double y1 = std::max({p[0].px.y(), p[1].px.y(), p[2].px.y()});
    const Vector2d a = p[0].px, b = p[1].px, c = p[2].px;
    const double area = (b - a).x() * (c - a).y() - (c - a).x() * (b - a).y();
    if (std::abs(area) < 1e-12) continue;
    for (int y = std::max(0, static_cast<int>(y0)); y <= std::min(img.h - 1, static_cast<int>(y1));
         ++y) {
      for (int x = std::max(0, static_cast<int>(x0));
           x <= std::min(img.w - 1, static_cast<int>(x1)); ++x) {
        const Vector2d q(x + 0.5, y + 0.5);
        const double w0 = ((b - q).x() * (c - q).y() - (c - q).x() * (b - q).y()) / area;
        const double w1 = ((c - q).x() * (a - q).y() - (a - q).x() * (c - q).y()) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * p[0].z + w1 * p[1].z + w2 * p[2].z;
        if (z >= img.depth[y * img.w + x]) continue;
        img.depth[y * img.w + x] = z;
        img.set(x, y, shade * (w0 * col[0] + w1 * col[1] + w2 * col[2]));
      }
    }
  }
}

// A polyline over the mesh: drawn where it is in front of the surface (within a small
// depth tolerance), dimmed where hidden.
void draw_polyline(Image& img, const Camera& cam, const std::vector<Vector3d>& pts, bool closed,
                   const Vector3d& color, double tol, int thickness) {
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i) {
    const Projected a = project(cam, pts[i]), b = project(cam, pts[(i + 1) % n]);
    if (!a.ok || !b.ok) continue;
    const int steps = std::max(1, static_cast<int>((b.px - a.px).norm() * 2));
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const Vector2d q = a.px + t * (b.px - a.px);
      const double z = a.z + t * (b.z - a.z);
      for (int dy = -thickness / 2; dy <= thickness / 2; ++dy)
        for (int dx = -thickness / 2; dx <= thickness / 2; ++dx) {
          const int x = static_cast<int>(q.x()) + dx, y = static_cast<int>(q.y()) + dy;
          if (x < 0 || y < 0 || x >= img.w || y >= img.h) continue;
          const bool visible = z <= img.depth[y * img.w + x] + tol;
          if (visible)
            img.set(x, y, color);
          else if (thickness > 1 && dx == 0 && dy == 0)
            img.set(x, y, 0.5 * color + Vector3d(0.5, 0.5, 0.5));
        }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"snapshot: draw a sketchbone run's result into a PNG"};
  std::string session_path, report_path, png_path;
  std::vector<double> from;
  bool fit = false;
  int select_step = -1;
  std::vector<int> size;
  app.add_option("session", session_path)->required();
  app.add_option("report", report_path)->required();
  app.add_option("png", png_path)->required();
  app.add_option("--from", from, "view direction from the target (x y z)")->expected(3);
  app.add_flag("--fit", fit, "frame the region of interest");
  app.add_option("--step", select_step, "which select step's result to draw (default: the last)");
  app.add_option("--size", size, "picture size in pixels (default: the camera's)")->expected(2);
  std::string posed_path;
  int deform_step = -1;
  app.add_option("--mesh", posed_path,
                 "draw this mesh (a posed one that save_mesh wrote) with the posed skeleton of a "
                 "deform step instead of the selection's cuts");
  app.add_option("--deform", deform_step, "with --mesh: which deform step (default: the last)");
  CLI11_PARSE(app, argc, argv);

  auto session = sketchbone::session::read_session_file(session_path);
  if (!session.ok()) {
    std::fprintf(stderr, "%s\n", session.error().message.c_str());
    return 1;
  }
  std::ifstream rin(report_path);
  const json report = json::parse(rin);
  sketchbone::Mesh mesh;
  const auto& source = session->mesh;
  if (!source.path.empty()) {
    auto loaded = sketchbone::load_mesh(source.path);
    if (!loaded.ok()) {
      std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
      return 1;
    }
    mesh = std::move(loaded->mesh);
  } else {
    auto shape = sketchbone::make_builtin(source.builtin, {source.builtin_faces});
    if (!shape.ok()) return 1;
    mesh = std::move(shape->mesh);
  }
  if (!posed_path.empty()) {
    auto posed = sketchbone::load_mesh(posed_path);
    if (!posed.ok() || posed->mesh.n_vertices() != mesh.n_vertices()) {
      std::fprintf(stderr, "%s: not a posed copy of the session's mesh\n", posed_path.c_str());
      return 1;
    }
    mesh = std::move(posed->mesh);
  }
  Camera cam = session->camera;

  const json* sel = nullptr;
  int seen = 0;
  for (const auto& s : report["steps"]) {
    if (!s.contains("selection")) continue;
    if (select_step < 0 || seen++ == select_step) sel = &s["selection"];
  }
  std::vector<Vector3d> colors(mesh.n_vertices(), Vector3d(0.8, 0.8, 0.8));
  if (sel)
    for (int v : (*sel)["roi_vertices"]) colors[v] = Vector3d(1.0, 0.75, 0.45);
  if (fit && sel) {
    Vector3d lo = Vector3d::Constant(1e300), hi = -lo;
    for (int v : (*sel)["roi_vertices"]) {
      lo = lo.cwiseMin(sketchbone::position(mesh, sketchbone::VertexHandle(v)));
      hi = hi.cwiseMax(sketchbone::position(mesh, sketchbone::VertexHandle(v)));
    }
    const Vector3d dir = (cam.eye - cam.target).normalized();
    cam.target = 0.5 * (lo + hi);
    cam.eye = cam.target + dir * (1.6 * (hi - lo).norm() / std::tan(cam.fov_y_deg * M_PI / 360));
  }
  if (from.size() == 3) {
    const double dist = (cam.eye - cam.target).norm();
    const Vector3d dir = Vector3d(from[0], from[1], from[2]).normalized();
    cam.eye = cam.target + dist * dir;
    if (std::abs(dir.dot(cam.up.normalized())) > 0.99) cam.up = Vector3d::UnitZ();
  }
  if (size.size() == 2) {
    cam.width = size[0];
    cam.height = size[1];
  }
  Image img(cam.width, cam.height);
  draw_mesh(img, cam, mesh, colors);
  const double tol = 0.01 * (cam.eye - cam.target).norm();
  const json* deformed = nullptr;
  int deforms = 0;
  for (const auto& s : report["steps"]) {
    if (!s.contains("fit")) continue;
    if (deform_step < 0 || deforms++ == deform_step) deformed = &s;
  }
  if (!posed_path.empty()) {
    if (deformed) {
      std::vector<Vector3d> joints;
      for (const auto& p : (*deformed)["joints"]) joints.push_back(vec3(p));
      draw_polyline(img, cam, joints, false, Vector3d(0.1, 0.2, 0.95), 1e300, 3);
      for (const auto& p : joints)
        draw_polyline(img, cam, {p, p}, false, Vector3d(0.0, 0.0, 0.4), 1e300, 7);
    }
  } else if (sel) {
    for (const auto& s : (*sel)["surface_strokes"]) {
      std::vector<Vector3d> pts;
      for (const auto& p : s) pts.push_back(vec3(p));
      draw_polyline(img, cam, pts, false, Vector3d(0.9, 0.1, 0.1), tol, 3);
    }
    for (const auto& cut : (*sel)["cuts"]) {
      std::vector<Vector3d> pts;
      for (const auto& p : cut["polygon"]) pts.push_back(vec3(p));
      draw_polyline(img, cam, pts, cut["closed"], Vector3d(0.1, 0.7, 0.1), tol, 1);
    }
    std::vector<Vector3d> skel;
    for (const auto& p : (*sel)["skeleton"]) skel.push_back(vec3(p));
    // The skeleton is inside the mesh: draw it over everything.
    draw_polyline(img, cam, skel, false, Vector3d(0.1, 0.2, 0.95), 1e300, 3);
    for (const auto& p : (*sel)["joints"]) {
      draw_polyline(img, cam, {vec3(p), vec3(p)}, false, Vector3d(0.0, 0.0, 0.4), 1e300, 7);
    }
  }
  if (!stbi_write_png(png_path.c_str(), img.w, img.h, 3, img.rgb.data(), img.w * 3)) return 1;
  return 0;
}
