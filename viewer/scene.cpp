#include "viewer/scene.h"

#include <array>

#include "deform/cut_cylinders.h"

namespace sketchbone::viewer {

using Eigen::Vector3d;

Rgb colour_of(Layer layer) {
  switch (layer) {
    case Layer::kStroke: return colours::kStroke;
    case Layer::kCut: return colours::kCut;
    case Layer::kSkeleton: return colours::kSkeleton;
    case Layer::kDrawing: return colours::kDrawing;
  }
  return colours::kStroke;
}

namespace {

// The unit normal of a triangle at these corners (zero when it has no area).
Vector3d triangle_normal(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Vector3d(n / len) : Vector3d::Zero();
}

}  // namespace

Scene build_scene(const session::Session& session, const SceneOptions& options) {
  Scene scene;
  const session::SessionState& st = session.state();
  const Mesh& rest = session.mesh();
  const std::size_t nv = rest.n_vertices();
  // The mesh as it is now: the rest mesh's vertices at the state's positions; normals are
  // the rest mesh's but round the vertices that moved, whose faces' normals are summed.
  scene.positions.reserve(nv);
  scene.normals.reserve(nv);
  scene.colours.assign(nv, colours::kMesh);
  std::vector<char> moved(nv, 0);
  for (auto v : rest.vertices()) {
    const Vector3d p = st.positions ? (*st.positions)[v.idx()] : position(rest, v);
    moved[v.idx()] = st.positions && p != position(rest, v);
    scene.positions.push_back(p.cast<float>());
    scene.normals.push_back(to_eigen(rest.normal(v)).cast<float>());
    scene.bounds.extend(p);
  }
  if (st.positions) {
    const auto& p = *st.positions;
    std::vector<char> touched(nv, 0);
    for (auto f : rest.faces()) {
      std::array<int, 3> c{};
      int k = 0;
      bool any = false;
      for (auto v : rest.fv_range(f)) any |= moved[c[k++] = v.idx()] != 0;
      if (!any) continue;
      for (int i : c) touched[i] = 1;
    }
    for (std::size_t v = 0; v < nv; ++v) {
      if (!touched[v]) continue;
      // (a vertex's whole fan: faces of it that did not move count too)
      Vector3d n = Vector3d::Zero();
      for (auto f : rest.vf_range(VertexHandle(static_cast<int>(v)))) {
        std::array<int, 3> c{};
        int k = 0;
        for (auto w : rest.fv_range(f)) c[k++] = w.idx();
        n += triangle_normal(p[c[0]], p[c[1]], p[c[2]]);
      }
      if (n.norm() > 0) n.normalize();
      scene.normals[v] = n.cast<float>();
    }
  }
  if (options.roi && st.chain())
    for (int v : st.chain()->selection->roi.vertices) scene.colours[v] = colours::kRoi;
  std::vector<char> hit;
  if (options.intersections && st.intersecting_faces) {
    hit.assign(rest.n_faces(), 0);
    for (int f : *st.intersecting_faces) hit[f] = 1;
  }
  scene.triangles.reserve(3 * rest.n_faces());
  for (auto f : rest.faces()) {
    const bool red = !hit.empty() && hit[f.idx()];
    scene.intersecting_faces += red;
    for (auto v : rest.fv_range(f)) {
      scene.triangles.push_back(static_cast<unsigned>(v.idx()));
      if (!red) continue;
      scene.red_positions.push_back(scene.positions[v.idx()]);
      scene.red_normals.push_back(scene.normals[v.idx()]);
    }
  }
  scene.cull_back_faces = session.index().outward;
  // Every chain: the current one with its strokes and joints, the others thinner.
  for (int c = 0; c < static_cast<int>(st.chains.size()); ++c) {
    const session::Chain& chain = st.chains[c];
    const bool current = c == st.current;
    const selection::Selection& sel = *chain.selection;
    const RigidMotion frame = session.chain_frame(st, c);
    // Posed, or carried by its parent since it was made: drawn from its rig.
    const bool posed = !chain.targets.empty() || !(frame.translation == chain.made_in.translation &&
                                                   frame.rotation.coeffs() ==
                                                       chain.made_in.rotation.coeffs());
    if (options.strokes && current && !posed)
      for (const auto& s : sel.surface_strokes)
        scene.lines.push_back({Layer::kStroke, s, 3, false});
    if (options.cuts) {
      if (posed) {
        const auto rings =
            deform::posed_cylinder(*chain.rig, deform::rest_cylinder(*chain.bound), chain.pose);
        for (std::size_t i = 0; i < rings.rings.size(); ++i) {
          auto polygon = rings.rings[i].polygon;
          for (auto& p : polygon) p = frame.apply(p);
          scene.lines.push_back({Layer::kCut, polygon, current ? 2.0f : 1.0f, sel.cuts[i].closed});
        }
      } else {
        for (const auto& cut : sel.cuts)
          scene.lines.push_back({Layer::kCut, cut.polygon, current ? 2.0f : 1.0f, cut.closed});
      }
    }
    if (options.skeleton) {
      const auto joints = posed ? session.chain_joints(st, c) : chain.joints.positions;
      if (current) {
        scene.lines.push_back(
            {Layer::kSkeleton, posed ? joints : sel.skeleton, 4, false, true});
        scene.points = joints;
      } else {
        scene.lines.push_back({Layer::kSkeleton, joints, 2, false, true});
      }
    }
    if (options.strokes && current && posed) {
      const Camera seen = moved_by(session.camera(), inverse(frame));
      for (const auto& t : chain.targets)
        if (t.camera == seen) scene.screen_lines.push_back({Layer::kStroke, t.stroke, 3});
    }
  }
  return scene;
}

}  // namespace sketchbone::viewer
