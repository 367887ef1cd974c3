#include "session/selection_export.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"

namespace sketchbone::session {

using Eigen::Vector3d;
using Eigen::Vector3f;

std::string selection_ply_path(const std::string& obj_path) {
  return std::filesystem::path(obj_path).replace_extension(".ply").string();
}

namespace {

std::string selection_obj_text(const selection::Selection& sel) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# sketchbone selection: cuts (green in the seed's figures), skeleton (blue),\n"
      << "# geodesic and surface strokes (red), as polylines\n";
  int next = 1;  // OBJ indices are 1-based
  auto polyline = [&](const std::string& name, const std::vector<Vector3d>& pts, bool closed) {
    if (pts.size() < 2) return;
    out << "o " << name << "\n";
    for (const auto& p : pts) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
    out << "l";
    for (std::size_t i = 0; i < pts.size(); ++i) out << ' ' << next + static_cast<int>(i);
    if (closed) out << ' ' << next;
    out << "\n";
    next += static_cast<int>(pts.size());
  };
  for (std::size_t i = 0; i < sel.cuts.size(); ++i)
    polyline("cut_" + std::to_string(i), sel.cuts[i].polygon, sel.cuts[i].closed);
  polyline("skeleton", sel.skeleton, false);
  if (sel.geodesic) polyline("geodesic", sel.geodesic->points, false);
  for (std::size_t i = 0; i < sel.surface_strokes.size(); ++i)
    polyline("stroke_" + std::to_string(i), sel.surface_strokes[i], false);
  return out.str();
}

}  // namespace

Status save_selection(const Mesh& mesh, const selection::Selection& sel,
                      const std::string& obj_path, const std::string& ply_path) {
  std::vector<Vector3f> colors(mesh.n_vertices(), Vector3f(0.72f, 0.72f, 0.72f));
  for (int v : sel.roi.vertices) colors[v] = Vector3f(0.95f, 0.55f, 0.15f);
  const std::string obj = selection_obj_text(sel);
  // Both files or neither: an earlier pair stays whole when either cannot be written.
  return write_files_atomically(
      {{obj_path,
        [&](const std::string& tmp) {
          std::ofstream out(tmp, std::ios::binary);
          out << obj;
          out.close();
          return static_cast<bool>(out);
        }},
       {ply_path.empty() ? selection_ply_path(obj_path) : ply_path,
        [&](const std::string& tmp) { return write_colored_ply(mesh, colors, tmp); }}});
}

}  // namespace sketchbone::session
