#include "skeleton/rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/geometry.h"

namespace sketchbone::skeleton {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using selection::Plane;

namespace {

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// The skeleton of the selection, root first, with its cut planes turned to face the tip.
struct Chain {
  std::vector<Vector3d> points;
  std::vector<Plane> planes;
  std::vector<double> arc;  // cumulative arc length

  // Arc length of a vertex: the slab between consecutive cut planes it lies in (nearest
  // to the skeleton when several hold it, as on the inside of a bend), the fraction of the
  // way between the two planes; outside every slab, the closest point of the polyline.
  double arc_of(const Vector3d& p) const {
    const std::size_t m = points.size();
    double best = std::numeric_limits<double>::infinity(), best_arc = 0;
    double prev = planes[0].signed_distance(p);
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const double next = planes[i + 1].signed_distance(p);
      if (prev >= 0 && next <= 0) {
        const double d = segment_distance(p, points[i], points[i + 1]);
        if (d < best) {
          best = d;
          const double t = prev - next > 0 ? prev / (prev - next) : 0.5;
          best_arc = arc[i] + t * (arc[i + 1] - arc[i]);
        }
      }
      prev = next;
    }
    if (std::isfinite(best)) return best_arc;
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const double t = segment_parameter(p, points[i], points[i + 1]);
      const double d = (p - (points[i] + t * (points[i + 1] - points[i]))).norm();
      if (d < best) {
        best = d;
        best_arc = arc[i] + t * (arc[i + 1] - arc[i]);
      }
    }
    return best_arc;
  }
};

Chain root_first_chain(const selection::Selection& sel) {
  Chain c;
  c.points = sel.skeleton;
  c.planes = sel.planes;
  if (!sel.root_at_first) {
    std::reverse(c.points.begin(), c.points.end());
    std::reverse(c.planes.begin(), c.planes.end());
  }
  const std::size_t m = c.points.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vector3d along = c.points[std::min(i + 1, m - 1)] - c.points[i > 0 ? i - 1 : 0];
    if (c.planes[i].normal.dot(along) < 0) c.planes[i].normal = -c.planes[i].normal;
  }
  c.arc.assign(m, 0);
  for (std::size_t i = 1; i < m; ++i)
    c.arc[i] = c.arc[i - 1] + (c.points[i] - c.points[i - 1]).norm();
  return c;
}

// The vertices beyond the tip cut: flooded from the outer ends of its crossed edges
// without entering the ROI. Empty when the flood reaches the root side too (the part
// beyond the tip touches the rest of the mesh elsewhere), or when it would hold more than
// half of the mesh.
std::vector<int> beyond_tip(const Mesh& mesh, const selection::Cut& tip_cut,
                            const std::vector<char>& in_roi, const std::vector<char>& root_side,
                            bool& joins_root_side) {
  joins_root_side = false;
  std::vector<char> seen(mesh.n_vertices(), 0);
  std::vector<int> stack, out;
  for (const auto& h : tip_cut.crossed) {
    for (auto v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)}) {
      if (in_roi[v.idx()] || seen[v.idx()]) continue;
      seen[v.idx()] = 1;
      stack.push_back(v.idx());
    }
  }
  const std::size_t limit = mesh.n_vertices() / 2;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (root_side[v]) {
      joins_root_side = true;
      return {};
    }
    out.push_back(v);
    if (out.size() > limit) return {};
    for (auto w : mesh.vv_range(VertexHandle(v))) {
      if (in_roi[w.idx()] || seen[w.idx()]) continue;
      seen[w.idx()] = 1;
      stack.push_back(w.idx());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

double root_blend_width(const Rig& rig) {
  const double first = std::max(rig.joint_arc[1] - rig.joint_arc[0], 1e-12);
  return std::min(std::max(rig.options.root_blend * first, 2 * rig.radius), 0.9 * first);
}

Influences influences_at(const Rig& rig, double s) {
  const int bones = rig.bones();
  const BindOptions& options = rig.options;
  auto length = [&](int b) { return std::max(rig.joint_arc[b + 1] - rig.joint_arc[b], 1e-12); };
  std::array<double, 2> w{1, 0};
  std::array<int, 2> bone{0, -1};
  int b = 0;
  while (b + 1 < bones && s > rig.joint_arc[b + 1]) ++b;
  bone[0] = b;
  // The joint nearer to s, if within its blend.
  for (int j : {b, b + 1}) {
    if (j <= 0 || j >= bones) continue;
    const double shorter = std::min(length(j - 1), length(j));
    const double h = std::min(std::max(options.joint_blend * shorter, rig.radius), 0.45 * shorter);
    if (h <= 0 || std::abs(s - rig.joint_arc[j]) >= h) continue;
    const double t = smoothstep((s - (rig.joint_arc[j] - h)) / (2 * h));  // 0: bone j-1
    bone = {j - 1, j};
    w = {1 - t, t};
  }
  const double h0 = root_blend_width(rig);
  const double hb = rig.root_band_width;  // the blend starts this far beyond the root cut
  const double fixed = h0 + hb > 0 ? 1 - smoothstep((s - rig.joint_arc[0] + hb) / (h0 + hb)) : 0.0;
  Influences inf;
  auto add = [&](int bn, double wt) {
    if (wt <= 1e-12) return;
    for (int k = 0; k < inf.count; ++k) {
      if (inf.bone[k] == bn) {
        inf.weight[k] += wt;
        return;
      }
    }
    inf.bone[inf.count] = bn;
    inf.weight[inf.count] = wt;
    ++inf.count;
  };
  add(-1, fixed);
  add(bone[0], (1 - fixed) * w[0]);
  if (bone[1] >= 0) add(bone[1], (1 - fixed) * w[1]);
  if (inf.count == 0) add(-1, 1);
  return inf;
}

Result<Rig> bind(const Mesh& mesh, const selection::Selection& sel, const Joints& joints,
                 const BindOptions& options) {
  if (sel.skeleton.size() < 2 || sel.planes.size() != sel.skeleton.size() ||
      joints.positions.size() < 2)
    return make_error("no_selection", "the selection has no skeleton to bind to");
  const Chain chain = root_first_chain(sel);
  const std::size_t m = chain.points.size();
  Rig rig;
  rig.options = options;
  rig.joints = joints.positions;
  rig.root_plane = chain.planes.front();
  rig.tip_plane = chain.planes.back();
  double circumference = 0;
  for (const auto& c : sel.cuts) circumference += c.circumference;
  rig.radius = circumference / (2 * std::numbers::pi * static_cast<double>(sel.cuts.size()));

  // Joints' arc lengths along the chain (their parameters are in the selection's order).
  for (double param : joints.skeleton_param) {
    if (!sel.root_at_first) param = static_cast<double>(m - 1) - param;
    const std::size_t i =
        std::min<std::size_t>(static_cast<std::size_t>(std::max(param, 0.0)), m - 2);
    const double t = std::clamp(param - static_cast<double>(i), 0.0, 1.0);
    rig.joint_arc.push_back(chain.arc[i] + t * (chain.arc[i + 1] - chain.arc[i]));
  }
  const int bones = rig.bones();
  rig.cut_arc = chain.arc;

  // Frames: the first from the bone's direction, each next one turned by the least
  // rotation between the bones' directions (no twist).
  for (int b = 0; b < bones; ++b) {
    const Vector3d d = (rig.joints[b + 1] - rig.joints[b]).normalized();
    Matrix3d f;
    if (b == 0) {
      const auto [u, v] = selection::plane_basis(d);
      f << d, u, v;
    } else {
      const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(rig.frames[b - 1].col(0), d);
      f = q.toRotationMatrix() * rig.frames[b - 1];
      f.col(0) = d;
    }
    rig.frames.push_back(f);
  }

  // Weights at an arc length: the bone it falls in, blended with the neighbour across a
  // joint within the blend width, and the fixed mesh blended in from the root cut.
  std::vector<char> moved(mesh.n_vertices(), 0);
  for (int v : sel.roi.vertices) moved[v] = 1;
  // The outer side of the root cut, to tell a beyond-tip flood that runs round to it.
  std::vector<char> root_side(mesh.n_vertices(), 0);
  const auto& root_cut = sel.root_at_first ? sel.cuts.front() : sel.cuts.back();
  const auto& tip_cut = sel.root_at_first ? sel.cuts.back() : sel.cuts.front();
  for (const auto& h : root_cut.crossed)
    for (auto v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)})
      if (!moved[v.idx()]) root_side[v.idx()] = 1;
  const std::vector<int> beyond =
      beyond_tip(mesh, tip_cut, moved, root_side, rig.held_beyond_tip);
  for (int v : beyond) moved[v] = 2;
  rig.tip_vertices = beyond;

  // The band beyond the root cut: the rest of the mesh the first bone reaches into, so that
  // a bend at the root spreads over both sides of it. A vertex there at distance z beyond
  // the root plane and d from the root cut's centre is moved by the first bone with the
  // weight the blend has at arc -z, faded to nothing from the cut's own reach (its farthest
  // point from the centre) to one band width past it: the weights are continuous across
  // the cut and reach zero inside the band, which is flooded from the cut over the rest of
  // the mesh while they are above zero (so it never jumps to another part).
  const double root_radius = root_cut.circumference / (2 * std::numbers::pi);
  double reach = 0;
  for (const auto& p : root_cut.polygon) reach = std::max(reach, (p - root_cut.centre).norm());
  std::vector<double> band_weight(mesh.n_vertices(), 0), band_arc(mesh.n_vertices(), 0);
  if (options.root_band > 0 && root_cut.closed && root_radius > 0) {
    const double h0 = root_blend_width(rig);
    rig.root_band_width = std::max(options.root_band * root_radius, 4 * root_radius - h0);
    const double hb = rig.root_band_width;
    // Beside the limb (the rest of the mesh on the limb's side of the root plane: a
    // neighbouring finger past the web, the other thigh past the crotch) the weight fades
    // out within two root radii of the plane, so a limb drags no neighbour far along.
    auto weight_at = [&](int v, double& z) {
      const Vector3d p = position(mesh, VertexHandle(v));
      z = chain.planes.front().signed_distance(p);
      const double along = smoothstep((std::min(z, 0.0) + hb) / (h0 + hb)) *
                           (1 - smoothstep(std::max(z, 0.0) / (2 * root_radius)));
      const double d = (p - root_cut.centre).norm();
      return along * (1 - smoothstep((d - reach) / hb));
    };
    std::vector<int> stack;
    std::vector<char> seen(mesh.n_vertices(), 0);
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      if (root_side[v]) stack.push_back(static_cast<int>(v)), seen[v] = 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      double z = 0;
      const double w = weight_at(v, z);
      if (w <= 1e-9) continue;
      moved[v] = 3;
      band_weight[v] = w;
      band_arc[v] = std::min(z, 0.0);
      for (auto n : mesh.vv_range(VertexHandle(v))) {
        if (moved[n.idx()] || seen[n.idx()]) continue;
        seen[n.idx()] = 1;
        stack.push_back(n.idx());
      }
    }
  }

  for (std::size_t v = 0; v < mesh.n_vertices(); ++v) {
    if (!moved[v]) continue;
    rig.vertices.push_back(static_cast<int>(v));
    if (moved[v] == 2) {
      Influences inf;
      inf.bone[0] = bones - 1;
      inf.weight[0] = 1;
      inf.count = 1;
      rig.influences.push_back(inf);
      rig.arc.push_back(rig.joint_arc.back());
      ++rig.beyond_tip;
      continue;
    }
    if (moved[v] == 3) {
      Influences inf;
      inf.bone = {-1, 0, -1, -1};
      inf.weight = {1 - band_weight[v], band_weight[v], 0, 0};
      inf.count = 2;
      rig.influences.push_back(inf);
      rig.arc.push_back(band_arc[v]);
      rig.band.emplace_back(static_cast<int>(v), band_weight[v]);
      continue;
    }
    const double s = chain.arc_of(position(mesh, VertexHandle(static_cast<int>(v))));
    rig.arc.push_back(s);
    rig.influences.push_back(influences_at(rig, s));
  }
  for (auto f : mesh.faces()) {
    for (auto v : mesh.fv_range(f)) {
      if (moved[v.idx()]) {
        rig.faces.push_back(f.idx());
        break;
      }
    }
  }
  return rig;
}

Rig moved_by(const Rig& rig, const RigidMotion& m) {
  Rig r = rig;
  for (auto& j : r.joints) j = m.apply(j);
  const Matrix3d turn = m.rotation.toRotationMatrix();
  for (auto& f : r.frames) f = turn * f;
  for (Plane* p : {&r.root_plane, &r.tip_plane}) {
    p->point = m.apply(p->point);
    p->normal = m.turn(p->normal);
  }
  return r;
}

}  // namespace sketchbone::skeleton
