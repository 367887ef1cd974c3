#include "deform/intersections.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>

#include "core/bvh.h"

namespace sketchbone::deform {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Closed 2D segments pq and rs meet.
bool segments_meet(const Vector2d& p, const Vector2d& q, const Vector2d& r, const Vector2d& s) {
  const double d1 = cross2(s - r, p - r), d2 = cross2(s - r, q - r);
  const double d3 = cross2(q - p, r - p), d4 = cross2(q - p, s - p);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Vector2d& a, const Vector2d& b, const Vector2d& c, double d) {
    return d == 0 && std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  return on(r, s, p, d1) || on(r, s, q, d2) || on(p, q, r, d3) || on(p, q, s, d4);
}

bool inside_2d(const std::array<Vector2d, 3>& t, const Vector2d& p) {
  const double a = cross2(t[1] - t[0], p - t[0]), b = cross2(t[2] - t[1], p - t[1]),
               c = cross2(t[0] - t[2], p - t[2]);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

// Two triangles in one plane (normal n): an edge of one crosses an edge of the other, or
// one holds a corner of the other.
bool coplanar_intersect(const Vector3d& n, const std::array<Vector3d, 3>& a,
                        const std::array<Vector3d, 3>& b) {
  int drop = 0;
  n.cwiseAbs().maxCoeff(&drop);
  const int i = (drop + 1) % 3, j = (drop + 2) % 3;
  std::array<Vector2d, 3> p, q;
  for (int k = 0; k < 3; ++k) {
    p[k] = {a[k][i], a[k][j]};
    q[k] = {b[k][i], b[k][j]};
  }
  for (int e = 0; e < 3; ++e)
    for (int f = 0; f < 3; ++f)
      if (segments_meet(p[e], p[(e + 1) % 3], q[f], q[(f + 1) % 3])) return true;
  return inside_2d(q, p[0]) || inside_2d(p, q[0]);
}

// The interval where a triangle crosses the line of the two planes, from its corners'
// projections on the line and signed distances to the other plane.
void interval(const std::array<double, 3>& p, const std::array<double, 3>& d, double& lo,
              double& hi) {
  int lone;  // the corner alone on its side
  if (d[0] * d[1] > 0) {
    lone = 2;
  } else if (d[0] * d[2] > 0) {
    lone = 1;
  } else if (d[1] * d[2] > 0 || d[0] != 0) {
    lone = 0;
  } else if (d[1] != 0) {
    lone = 1;
  } else {
    lone = 2;
  }
  const int o1 = (lone + 1) % 3, o2 = (lone + 2) % 3;
  const double t1 = p[lone] + (p[o1] - p[lone]) * d[lone] / (d[lone] - d[o1]);
  const double t2 = p[lone] + (p[o2] - p[lone]) * d[lone] / (d[lone] - d[o2]);
  lo = std::min(t1, t2);
  hi = std::max(t1, t2);
}

}  // namespace

bool triangles_intersect(const Vector3d& a0, const Vector3d& a1, const Vector3d& a2,
                         const Vector3d& b0, const Vector3d& b1, const Vector3d& b2) {
  const std::array<Vector3d, 3> a{a0, a1, a2}, b{b0, b1, b2};
  const Vector3d nb = (b1 - b0).cross(b2 - b0), na = (a1 - a0).cross(a2 - a0);
  // Distances below rounding of the coordinates count as on the plane.
  const double scale = std::max({a0.cwiseAbs().maxCoeff(), a1.cwiseAbs().maxCoeff(),
                                 a2.cwiseAbs().maxCoeff(), b0.cwiseAbs().maxCoeff(),
                                 b1.cwiseAbs().maxCoeff(), b2.cwiseAbs().maxCoeff(), 1e-300});
  auto snap = [&](double d, const Vector3d& n) {
    return std::abs(d) < 1e-12 * scale * n.norm() ? 0.0 : d;
  };
  std::array<double, 3> da, db;
  for (int k = 0; k < 3; ++k) da[k] = snap(nb.dot(a[k] - b0), nb);
  if ((da[0] > 0 && da[1] > 0 && da[2] > 0) || (da[0] < 0 && da[1] < 0 && da[2] < 0)) return false;
  for (int k = 0; k < 3; ++k) db[k] = snap(na.dot(b[k] - a0), na);
  if ((db[0] > 0 && db[1] > 0 && db[2] > 0) || (db[0] < 0 && db[1] < 0 && db[2] < 0)) return false;
  if (da[0] == 0 && da[1] == 0 && da[2] == 0) return coplanar_intersect(na, a, b);
  const Vector3d line = na.cross(nb);
  int axis = 0;
  line.cwiseAbs().maxCoeff(&axis);
  std::array<double, 3> pa, pb;
  for (int k = 0; k < 3; ++k) {
    pa[k] = a[k][axis];
    pb[k] = b[k][axis];
  }
  double alo, ahi, blo, bhi;
  interval(pa, da, alo, ahi);
  interval(pb, db, blo, bhi);
  return ahi >= blo && bhi >= alo;
}

namespace {

// A BVH over some faces of a mesh (box i is faces[i]'s) at given vertex positions.
struct FaceSet {
  std::vector<int> faces;
  BoxTree tree;
};

FaceSet face_set(const BvhDevice& device, const std::vector<std::array<int, 3>>& corners,
                 const std::vector<Vector3d>& p, std::vector<int> faces) {
  std::vector<Eigen::AlignedBox3d> boxes;
  boxes.reserve(faces.size());
  for (int f : faces) {
    const auto& c = corners[f];
    Vector3d lo = p[c[0]], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(p[c[k]]);
      hi = hi.cwiseMax(p[c[k]]);
    }
    // Widened by a relative hair, so that touching faces stay candidates.
    const double pad =
        1e-6 * ((hi - lo).norm() + std::max(hi.cwiseAbs().maxCoeff(), lo.cwiseAbs().maxCoeff()));
    lo.array() -= pad;
    hi.array() += pad;
    boxes.emplace_back(lo, hi);
  }
  auto tree = BoxTree::build(device, boxes);
  // With a device in hand, Embree's only failure is memory.
  if (!tree.ok()) throw std::bad_alloc();
  return {std::move(faces), std::move(tree).value()};
}

// Collides two face sets (or one with itself) and keeps the pairs whose triangles meet.
std::vector<std::pair<int, int>> collide_sets(const FaceSet& a, const FaceSet& b,
                                              const std::vector<std::array<int, 3>>& corners,
                                              const std::vector<Vector3d>& p) {
  std::mutex lock;
  std::vector<std::pair<int, int>> hits;
  overlapping_boxes(a.tree, b.tree, [&](std::span<const std::pair<int, int>> candidates) {
    std::vector<std::pair<int, int>> found;
    for (const auto& [i, j] : candidates) {
      const int f = a.faces[i], g = b.faces[j];
      // A set with itself reports most pairs in both orders, but not all: each order is
      // tested, and the hits are made unique.
      if (f == g) continue;
      const auto &x = corners[f], &y = corners[g];
      bool shared = false;
      for (int u : x)
        for (int v : y) shared |= u == v;
      if (shared) continue;
      if (triangles_intersect(p[x[0]], p[x[1]], p[x[2]], p[y[0]], p[y[1]], p[y[2]]))
        found.emplace_back(std::min(f, g), std::max(f, g));
    }
    if (found.empty()) return;
    std::lock_guard<std::mutex> guard(lock);
    hits.insert(hits.end(), found.begin(), found.end());
  });
  std::sort(hits.begin(), hits.end());
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  return hits;
}

std::vector<std::array<int, 3>> face_corners(const Mesh& mesh) {
  std::vector<std::array<int, 3>> corners;
  corners.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) c[k++] = v.idx();
    corners.push_back(c);
  }
  return corners;
}

std::vector<Vector3d> points_of(const Mesh& mesh) {
  std::vector<Vector3d> p;
  p.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) p.push_back(position(mesh, v));
  return p;
}

}  // namespace

std::vector<std::pair<int, int>> intersecting_face_pairs(const BvhDevice& device,
                                                         const Mesh& mesh,
                                                         const std::vector<Vector3d>& positions) {
  const std::vector<Vector3d> own = positions.empty() ? points_of(mesh) : std::vector<Vector3d>{};
  const auto& p = positions.empty() ? own : positions;
  const auto corners = face_corners(mesh);
  if (corners.size() < 2) return {};
  std::vector<int> faces(corners.size());
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  const FaceSet all = face_set(device, corners, p, std::move(faces));
  return collide_sets(all, all, corners, p);
}

struct SelfIntersections::Impl {
  BvhDevice device;
  std::vector<std::array<int, 3>> corners;
  std::vector<Vector3d> rest;
  std::vector<int> moving;                       // the faces that may move
  std::optional<FaceSet> still;                  // the faces that never do, at rest
  std::vector<std::pair<int, int>> input_pairs;  // the input's own, involving a moving face
};

SelfIntersections::SelfIntersections(const BvhDevice& device, const Mesh& mesh,
                                     std::vector<int> moving_faces)
    : impl_(std::make_unique<Impl>(Impl{device, face_corners(mesh), points_of(mesh), {}, {}, {}})) {
  std::sort(moving_faces.begin(), moving_faces.end());
  impl_->moving = std::move(moving_faces);
  std::vector<char> moves(impl_->corners.size(), 0);
  for (int f : impl_->moving) moves[f] = 1;
  std::vector<int> still;
  for (std::size_t f = 0; f < moves.size(); ++f)
    if (!moves[f]) still.push_back(static_cast<int>(f));
  impl_->still = face_set(device, impl_->corners, impl_->rest, std::move(still));
  impl_->input_pairs = pairs(impl_->rest);
}

SelfIntersections::~SelfIntersections() = default;

std::vector<std::pair<int, int>> SelfIntersections::pairs(
    const std::vector<Vector3d>& positions) const {
  if (impl_->moving.empty()) return {};
  const FaceSet moved = face_set(impl_->device, impl_->corners, positions, impl_->moving);
  auto out = collide_sets(moved, *impl_->still, impl_->corners, positions);
  const auto self = collide_sets(moved, moved, impl_->corners, positions);
  out.insert(out.end(), self.begin(), self.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

const std::vector<std::pair<int, int>>& SelfIntersections::input_pairs() const {
  return impl_->input_pairs;
}

std::vector<std::pair<int, int>> SelfIntersections::new_pairs(
    const std::vector<Vector3d>& positions) const {
  return deform::new_pairs(impl_->input_pairs, pairs(positions));
}

std::vector<std::pair<int, int>> new_pairs(const std::vector<std::pair<int, int>>& before,
                                           const std::vector<std::pair<int, int>>& now) {
  std::vector<std::pair<int, int>> out;
  std::set_difference(now.begin(), now.end(), before.begin(), before.end(),
                      std::back_inserter(out));
  return out;
}

}  // namespace sketchbone::deform
