#include "viewer/scene.h"

#include "deform/cut_cylinders.h"
#include "deform/intersections.h"

namespace sketchbone::viewer {

using Eigen::Vector3d;

namespace {

// Faces that make a pair the rest mesh did not have: only faces with a moved corner can.
std::vector<char> intersecting_faces(const Mesh& rest, const std::vector<Vector3d>& positions) {
  std::vector<char> moved(rest.n_vertices(), 0);
  for (auto v : rest.vertices()) moved[v.idx()] = positions[v.idx()] != position(rest, v);
  std::vector<int> faces;
  for (auto f : rest.faces())
    for (auto v : rest.fv_range(f))
      if (moved[v.idx()]) {
        faces.push_back(f.idx());
        break;
      }
  std::vector<char> hit(rest.n_faces(), 0);
  if (faces.empty()) return hit;
  const deform::SelfIntersections tester(rest, faces);
  for (const auto& [f, g] : tester.new_pairs(positions)) hit[f] = hit[g] = 1;
  return hit;
}

}  // namespace

Scene build_scene(const session::Session& session, const SceneOptions& options) {
  Scene scene;
  const session::SessionState& st = session.state();
  const Mesh mesh = session.current_mesh();
  std::vector<Rgb> vertex_colour(mesh.n_vertices(), colours::kMesh);
  if (options.roi && st.selection)
    for (int v : st.selection->roi.vertices) vertex_colour[v] = colours::kRoi;
  std::vector<char> hit;
  if (options.intersections && st.positions)
    hit = intersecting_faces(session.mesh(), *st.positions);
  scene.positions.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    scene.positions.push_back(position(mesh, v).cast<float>());
    scene.normals.push_back(to_eigen(mesh.normal(v)).cast<float>());
    scene.colours.push_back(vertex_colour[v.idx()]);
  }
  scene.triangles.reserve(3 * mesh.n_faces());
  for (auto f : mesh.faces()) {
    const bool red = !hit.empty() && hit[f.idx()];
    scene.intersecting_faces += red;
    for (auto v : mesh.fv_range(f)) {
      scene.triangles.push_back(static_cast<unsigned>(v.idx()));
      if (!red) continue;
      scene.red_positions.push_back(scene.positions[v.idx()]);
      scene.red_normals.push_back(scene.normals[v.idx()]);
    }
  }
  for (auto v : mesh.vertices()) scene.bounds.extend(position(mesh, v));
  if (session.index().closed) {  // outward when its signed volume is positive
    double volume = 0;
    for (std::size_t f = 0; f < scene.triangles.size(); f += 3) {
      const Vector3d a = scene.positions[scene.triangles[f]].cast<double>(),
                     b = scene.positions[scene.triangles[f + 1]].cast<double>(),
                     c = scene.positions[scene.triangles[f + 2]].cast<double>();
      volume += a.dot(b.cross(c));
    }
    scene.cull_back_faces = volume > 0;
  }
  if (!st.selection) return scene;
  const selection::Selection& sel = *st.selection;
  const bool posed = st.deform.has_value() && st.rig;
  if (options.strokes && !posed)
    for (const auto& s : sel.surface_strokes)
      scene.lines.push_back({s, colours::kStroke, 3, false});
  if (options.cuts) {
    if (posed) {
      const auto rings = deform::posed_cylinder(*st.rig, deform::rest_cylinder(sel), st.pose);
      for (std::size_t i = 0; i < rings.rings.size(); ++i)
        scene.lines.push_back({rings.rings[i].polygon, colours::kCut, 2, sel.cuts[i].closed});
    } else {
      for (const auto& c : sel.cuts) scene.lines.push_back({c.polygon, colours::kCut, 2, c.closed});
    }
  }
  if (options.skeleton) {
    if (posed) {
      const auto joints = deform::posed_joints(*st.rig, st.pose);
      scene.lines.push_back({joints, colours::kSkeleton, 4, false, true});
      scene.points = joints;
    } else {
      scene.lines.push_back({sel.skeleton, colours::kSkeleton, 4, false, true});
      if (st.joints) scene.points = st.joints->positions;
    }
  }
  if (options.strokes && posed)
    for (const auto& t : st.targets)
      if (t.camera == session.camera())
        scene.screen_lines.push_back({t.stroke, colours::kStroke, 3});
  return scene;
}

}  // namespace sketchbone::viewer
