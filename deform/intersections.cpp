#include "deform/intersections.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <iterator>
#include <memory>
#include <mutex>
#include <new>
#include <span>
#include <unordered_map>

#include "core/bvh.h"
#include "core/predicates.h"

namespace sketchbone::deform {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

using Tri = std::array<Vector3d, 3>;

// The two coordinates kept when a triangle is seen along the axis its normal is largest
// on: dropping a coordinate is exact, so the 2D orientations stay exact.
std::array<Vector2d, 3> dropped(const Tri& t, int drop) {
  const int i = (drop + 1) % 3, j = (drop + 2) % 3;
  return {Vector2d(t[0][i], t[0][j]), Vector2d(t[1][i], t[1][j]), Vector2d(t[2][i], t[2][j])};
}

// Closed 2D segments pq and rs meet.
bool segments_meet(const Vector2d& p, const Vector2d& q, const Vector2d& r, const Vector2d& s) {
  const int d1 = orient2d(r, s, p), d2 = orient2d(r, s, q);
  const int d3 = orient2d(p, q, r), d4 = orient2d(p, q, s);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  // A point on the other segment's line: between its ends (coordinate comparisons, exact).
  auto on = [](const Vector2d& a, const Vector2d& b, const Vector2d& c, int d) {
    return d == 0 && std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  return on(r, s, p, d1) || on(r, s, q, d2) || on(p, q, r, d3) || on(p, q, s, d4);
}

// p in the closed triangle t (either orientation, not degenerate).
bool inside_2d(const std::array<Vector2d, 3>& t, const Vector2d& p) {
  const int a = orient2d(t[0], t[1], p), b = orient2d(t[1], t[2], p), c = orient2d(t[2], t[0], p);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

// The axis a triangle's normal is largest on, or -1 when the triangle has no area (all its
// projections are degenerate: exactly).
int normal_axis(const Tri& t) {
  const Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
  int best = -1;
  double most = -1;
  for (int drop = 0; drop < 3; ++drop) {
    const auto p = dropped(t, drop);
    if (orient2d(p[0], p[1], p[2]) != 0 && std::abs(n[drop]) > most) {
      most = std::abs(n[drop]);
      best = drop;
    }
  }
  return best;
}

// Two triangles in one plane, seen along the axis `drop` where the first has area: an edge
// of one crosses an edge of the other, or one holds a corner of the other.
bool coplanar_intersect(const Tri& a, const Tri& b, int drop) {
  const auto p = dropped(a, drop), q = dropped(b, drop);
  for (int e = 0; e < 3; ++e)
    for (int f = 0; f < 3; ++f)
      if (segments_meet(p[e], p[(e + 1) % 3], q[f], q[(f + 1) % 3])) return true;
  return inside_2d(p, q[0]) || (orient2d(q[0], q[1], q[2]) != 0 && inside_2d(q, p[0]));
}

// Closed 3D segments pq and rs meet: they lie in one plane and meet seen along every
// axis (one of the three views is one-to-one on their plane or line; where they meet,
// every view shows it).
bool segments_meet_3d(const Vector3d& p, const Vector3d& q, const Vector3d& r, const Vector3d& s) {
  if (orient3d(p, q, r, s) != 0) return false;
  for (int drop = 0; drop < 3; ++drop) {
    const auto u = dropped(Tri{p, q, r}, drop), v = dropped(Tri{s, s, s}, drop);
    if (!segments_meet(u[0], u[1], u[2], v[0])) return false;
  }
  return true;
}

// The closed segment pq and the closed triangle t (with area, along `drop`).
bool segment_meets_triangle(const Vector3d& p, const Vector3d& q, const Tri& t, int drop) {
  const int sp = orient3d(t[0], t[1], t[2], p), sq = orient3d(t[0], t[1], t[2], q);
  if (sp * sq > 0) return false;
  if (sp == 0 && sq == 0) {
    const auto tt = dropped(t, drop);
    const auto s = dropped(Tri{p, q, q}, drop);
    for (int e = 0; e < 3; ++e)
      if (segments_meet(s[0], s[1], tt[e], tt[(e + 1) % 3])) return true;
    return inside_2d(tt, s[0]);
  }
  // The line pq passes through the closed triangle: it turns the same way (or not at all)
  // about each of its edges.
  const int a = orient3d(p, q, t[0], t[1]), b = orient3d(p, q, t[1], t[2]),
            c = orient3d(p, q, t[2], t[0]);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

// Triangles whose corners all lie in each other's planes: coplanar, or one of them (or
// both) without area, which has no plane of its own and is taken as its edges.
bool in_one_plane(const Tri& a, const Tri& b) {
  const int drop_a = normal_axis(a), drop_b = normal_axis(b);
  if (drop_a >= 0 && drop_b >= 0) return coplanar_intersect(a, b, drop_a);
  if (drop_a < 0 && drop_b < 0) {
    for (int e = 0; e < 3; ++e)
      for (int f = 0; f < 3; ++f)
        if (segments_meet_3d(a[e], a[(e + 1) % 3], b[f], b[(f + 1) % 3])) return true;
    return false;
  }
  const Tri& flat = drop_a < 0 ? a : b;
  const Tri& full = drop_a < 0 ? b : a;
  const int drop = drop_a < 0 ? drop_b : drop_a;
  for (int e = 0; e < 3; ++e)
    if (segment_meets_triangle(flat[e], flat[(e + 1) % 3], full, drop)) return true;
  return false;
}

// Guigue and Devillers' test ("Fast and robust triangle-triangle overlap test using
// orientation predicates", 2003), on exact orientations. The triangles have been put so
// that p1 lies alone on its side of triangle 2's plane (or on it, q1 and r1 not on the
// same side as nothing) and p2 alone on the positive side of triangle 1's: they meet when
// the two intervals where they cross the planes' common line overlap, two orientations.
bool check_min_max(const Vector3d& p1, const Vector3d& q1, const Vector3d& r1,
                   const Vector3d& p2, const Vector3d& q2, const Vector3d& r2) {
  if (orient3d(q2, p2, p1, q1) > 0) return false;
  return orient3d(r2, p2, r1, p1) <= 0;
}

bool tri_tri_3d(const Vector3d& p1, const Vector3d& q1, const Vector3d& r1, const Vector3d& p2,
                const Vector3d& q2, const Vector3d& r2, int dp2, int dq2, int dr2,
                const Tri& a, const Tri& b) {
  if (dp2 > 0) {
    if (dq2 > 0) return check_min_max(p1, r1, q1, r2, p2, q2);
    if (dr2 > 0) return check_min_max(p1, r1, q1, q2, r2, p2);
    return check_min_max(p1, q1, r1, p2, q2, r2);
  }
  if (dp2 < 0) {
    if (dq2 < 0) return check_min_max(p1, q1, r1, r2, p2, q2);
    if (dr2 < 0) return check_min_max(p1, q1, r1, q2, r2, p2);
    return check_min_max(p1, r1, q1, p2, q2, r2);
  }
  if (dq2 < 0) {
    if (dr2 >= 0) return check_min_max(p1, r1, q1, q2, r2, p2);
    return check_min_max(p1, q1, r1, p2, q2, r2);
  }
  if (dq2 > 0) {
    if (dr2 > 0) return check_min_max(p1, r1, q1, p2, q2, r2);
    return check_min_max(p1, q1, r1, q2, r2, p2);
  }
  if (dr2 > 0) return check_min_max(p1, q1, r1, r2, p2, q2);
  if (dr2 < 0) return check_min_max(p1, r1, q1, r2, p2, q2);
  return in_one_plane(a, b);
}

}  // namespace

bool triangles_intersect(const Vector3d& a0, const Vector3d& a1, const Vector3d& a2,
                         const Vector3d& b0, const Vector3d& b1, const Vector3d& b2) {
  const Tri a{a0, a1, a2}, b{b0, b1, b2};
  const Vector3d &p1 = a0, &q1 = a1, &r1 = a2, &p2 = b0, &q2 = b1, &r2 = b2;
  const int dp1 = orient3d(p1, p2, q2, r2), dq1 = orient3d(q1, p2, q2, r2),
            dr1 = orient3d(r1, p2, q2, r2);
  if (dp1 * dq1 > 0 && dp1 * dr1 > 0) return false;
  const int dp2 = orient3d(p2, p1, q1, r1), dq2 = orient3d(q2, p1, q1, r1),
            dr2 = orient3d(r2, p1, q1, r1);
  if (dp2 * dq2 > 0 && dp2 * dr2 > 0) return false;
  // Turned so that p1 lies alone on its side.
  if (dp1 > 0) {
    if (dq1 > 0) return tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2, a, b);
    if (dr1 > 0) return tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2, a, b);
    return tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2, a, b);
  }
  if (dp1 < 0) {
    if (dq1 < 0) return tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2, a, b);
    if (dr1 < 0) return tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2, a, b);
    return tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2, a, b);
  }
  if (dq1 < 0) {
    if (dr1 >= 0) return tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2, a, b);
    return tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2, a, b);
  }
  if (dq1 > 0) {
    if (dr1 > 0) return tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2, a, b);
    return tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2, a, b);
  }
  if (dr1 > 0) return tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2, a, b);
  if (dr1 < 0) return tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2, a, b);
  return in_one_plane(a, b);
}

bool faces_intersect(const std::array<int, 3>& x, const std::array<int, 3>& y,
                     const std::vector<Vector3d>& p) {
  for (int u : x)
    for (int v : y)
      if (u == v) return false;
  return triangles_intersect(p[x[0]], p[x[1]], p[x[2]], p[y[0]], p[y[1]], p[y[2]]);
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

// Collides two face sets (or one with itself) and keeps the pairs whose triangles meet
// (b's faces that `skip` marks, where given, not tested).
std::vector<std::pair<int, int>> collide_sets(const FaceSet& a, const FaceSet& b,
                                              const std::vector<std::array<int, 3>>& corners,
                                              const std::vector<Vector3d>& p,
                                              const std::vector<char>* skip = nullptr) {
  std::mutex lock;
  std::vector<std::pair<int, int>> hits;
  overlapping_boxes(a.tree, b.tree, [&](std::span<const std::pair<int, int>> candidates) {
    std::vector<std::pair<int, int>> found;
    for (const auto& [i, j] : candidates) {
      const int f = a.faces[i], g = b.faces[j];
      // A set with itself reports most pairs in both orders, but not all: each order is
      // tested, and the hits are made unique.
      if (f == g || (skip && (*skip)[g])) continue;
      if (faces_intersect(corners[f], corners[g], p))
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
  std::vector<int> moving;               // the faces that may move
  std::shared_ptr<const FaceSet> still;  // the faces that never do, at rest: or another
                                         // test's, with some that move here
  std::vector<char> not_still;           // ... those, marked (empty: none)
  std::vector<std::pair<int, int>> input_pairs;  // the input's own, involving a moving face

  // What to skip of `still` in a collision with it (nullptr: nothing).
  const std::vector<char>* still_skip() const { return not_still.empty() ? nullptr : &not_still; }
};

SelfIntersections::SelfIntersections(const BvhDevice& device, const Mesh& mesh,
                                     std::vector<int> moving_faces)
    : impl_(std::make_unique<Impl>(Impl{device, face_corners(mesh), points_of(mesh), {}, {}, {}, {}})) {
  std::sort(moving_faces.begin(), moving_faces.end());
  impl_->moving = std::move(moving_faces);
  std::vector<char> moves(impl_->corners.size(), 0);
  for (int f : impl_->moving) moves[f] = 1;
  std::vector<int> still;
  for (std::size_t f = 0; f < moves.size(); ++f)
    if (!moves[f]) still.push_back(static_cast<int>(f));
  impl_->still = std::make_shared<const FaceSet>(
      face_set(device, impl_->corners, impl_->rest, std::move(still)));
  impl_->input_pairs = pairs(impl_->rest);
}

SelfIntersections::SelfIntersections(const BvhDevice& device, const Mesh& mesh,
                                     std::vector<int> moving_faces, const SelfIntersections& known)
    : impl_(std::make_unique<Impl>(Impl{device, face_corners(mesh), points_of(mesh), {}, {}, {}, {}})) {
  std::sort(moving_faces.begin(), moving_faces.end());
  impl_->moving = std::move(moving_faces);
  const std::size_t n = impl_->corners.size();
  assert(known.impl_->corners.size() == n);  // (of the same mesh)
  std::vector<char> moves(n, 0), was_known(n, 0);
  for (int f : impl_->moving) moves[f] = 1;
  for (int f : known.impl_->moving) was_known[f] = 1;
  std::vector<int> still, unknown;  // unknown: moving, not known's
  for (std::size_t f = 0; f < n; ++f) {
    if (!moves[f]) still.push_back(static_cast<int>(f));
    if (moves[f] && !was_known[f]) unknown.push_back(static_cast<int>(f));
  }
  if (std::includes(impl_->moving.begin(), impl_->moving.end(), known.impl_->moving.begin(),
                    known.impl_->moving.end())) {
    // Every still face here is still in `known`: its tree is shared, the faces that move
    // here marked.
    impl_->still = known.impl_->still;
    impl_->not_still = known.impl_->not_still;
    if (!unknown.empty()) {
      impl_->not_still.resize(n, 0);
      for (int f : unknown) impl_->not_still[f] = 1;
    }
  } else {
    impl_->still = std::make_shared<const FaceSet>(
        face_set(device, impl_->corners, impl_->rest, std::move(still)));
  }
  // Every input pair with a known face is known's; those of two other faces with a moving
  // one are found among the unknown faces and against the still ones (which finds some of
  // known's again: the pairs are made unique).
  for (const auto& [f, g] : known.impl_->input_pairs)
    if (moves[f] || moves[g]) impl_->input_pairs.emplace_back(f, g);
  if (!unknown.empty()) {
    const FaceSet fresh = face_set(device, impl_->corners, impl_->rest, std::move(unknown));
    auto found = collide_sets(fresh, fresh, impl_->corners, impl_->rest);
    if (!impl_->still->faces.empty()) {
      const auto beside =
          collide_sets(fresh, *impl_->still, impl_->corners, impl_->rest, impl_->still_skip());
      found.insert(found.end(), beside.begin(), beside.end());
    }
    impl_->input_pairs.insert(impl_->input_pairs.end(), found.begin(), found.end());
  }
  std::sort(impl_->input_pairs.begin(), impl_->input_pairs.end());
  impl_->input_pairs.erase(std::unique(impl_->input_pairs.begin(), impl_->input_pairs.end()),
                           impl_->input_pairs.end());
}

SelfIntersections::~SelfIntersections() = default;

std::vector<std::pair<int, int>> SelfIntersections::pairs(
    const std::vector<Vector3d>& positions) const {
  if (impl_->moving.empty()) return {};
  const FaceSet moved = face_set(impl_->device, impl_->corners, positions, impl_->moving);
  auto out = collide_sets(moved, *impl_->still, impl_->corners, positions, impl_->still_skip());
  const auto self = collide_sets(moved, moved, impl_->corners, positions);
  out.insert(out.end(), self.begin(), self.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

const std::vector<std::pair<int, int>>& SelfIntersections::input_pairs() const {
  return impl_->input_pairs;
}

struct SelfIntersections::Baseline {
  // The moving faces at the baseline's positions, in parts: a tree of some of them (another
  // baseline's, shared) and those of its faces that are not where it has them (`stale`,
  // marked; empty: none), each face where it is in exactly one part.
  struct Part {
    std::shared_ptr<const FaceSet> set;
    std::vector<char> stale;
  };
  std::vector<Part> moving;
  std::vector<std::pair<int, int>> pairs;  // there, each with a moving face
};

std::shared_ptr<const SelfIntersections::Baseline> SelfIntersections::baseline(
    const std::vector<Vector3d>& positions) const {
  auto b = std::make_shared<Baseline>();
  if (impl_->moving.empty()) return b;
  const auto& moving = *b->moving
                            .emplace_back(Baseline::Part{
                                std::make_shared<const FaceSet>(face_set(
                                    impl_->device, impl_->corners, positions, impl_->moving)),
                                {}})
                            .set;
  b->pairs = collide_sets(moving, *impl_->still, impl_->corners, positions, impl_->still_skip());
  const auto self = collide_sets(moving, moving, impl_->corners, positions);
  b->pairs.insert(b->pairs.end(), self.begin(), self.end());
  std::sort(b->pairs.begin(), b->pairs.end());
  b->pairs.erase(std::unique(b->pairs.begin(), b->pairs.end()), b->pairs.end());
  return b;
}

std::shared_ptr<const SelfIntersections::Baseline> SelfIntersections::baseline(
    const std::vector<Vector3d>& positions, const SelfIntersections& known, const Baseline& from,
    const std::vector<int>& touched) const {
  const std::size_t n = impl_->corners.size();
  assert(known.impl_->corners.size() == n);  // (of the same mesh)
  assert(std::includes(impl_->moving.begin(), impl_->moving.end(), known.impl_->moving.begin(),
                       known.impl_->moving.end()));
  auto b = std::make_shared<Baseline>();
  if (impl_->moving.empty()) return b;
  std::vector<char> known_moving(n, 0);
  for (int f : known.impl_->moving) known_moving[f] = 1;
  // known's faces where `from` has them, in its parts (those touched since marked stale
  // there), the touched ones and the others where they are now
  b->moving = from.moving;
  if (!touched.empty()) {
    for (auto& part : b->moving) {
      part.stale.resize(n, 0);
      for (int f : touched) part.stale[f] = 1;
    }
    b->moving.push_back(
        {std::make_shared<const FaceSet>(face_set(impl_->device, impl_->corners, positions, touched)),
         {}});
  }
  std::vector<int> others;
  for (int f : impl_->moving)
    if (!known_moving[f]) others.push_back(f);
  if (!others.empty())
    b->moving.push_back({std::make_shared<const FaceSet>(
                             face_set(impl_->device, impl_->corners, positions, std::move(others))),
                         {}});
  // A pair with a face moving in `known` is known's; one of two others has every corner
  // at rest, so it is an input pair.
  b->pairs = known.all_pairs(from, positions, touched);
  for (const auto& [f, g] : impl_->input_pairs)
    if (!known_moving[f] && !known_moving[g]) b->pairs.emplace_back(f, g);
  std::sort(b->pairs.begin(), b->pairs.end());
  b->pairs.erase(std::unique(b->pairs.begin(), b->pairs.end()), b->pairs.end());
  return b;
}

std::vector<std::pair<int, int>> SelfIntersections::new_pairs(
    const Baseline& baseline, const std::vector<Vector3d>& positions,
    const std::vector<int>& touched) const {
  return deform::new_pairs(impl_->input_pairs, all_pairs(baseline, positions, touched));
}

std::vector<std::pair<int, int>> SelfIntersections::all_pairs(
    const Baseline& baseline, const std::vector<Vector3d>& positions,
    const std::vector<int>& touched) const {
  if (baseline.moving.empty()) return {};  // no moving face
  auto is_touched = [&](int f) { return std::binary_search(touched.begin(), touched.end(), f); };
  // The pairs of faces that did not move are the baseline's; those with a face that did
  // are found by the moved faces against the still ones, each other, and the baseline's
  // others (each where the baseline has it: the moved faces' and the stale ones' boxes
  // there skipped; every pair of two moved faces is found among themselves; each
  // candidate is tested exactly at `positions`).
  std::vector<std::pair<int, int>> out;
  for (const auto& [f, g] : baseline.pairs)
    if (!is_touched(f) && !is_touched(g)) out.emplace_back(f, g);
  if (!touched.empty()) {
    const FaceSet moved = face_set(impl_->device, impl_->corners, positions, touched);
    std::vector<char> moved_face(impl_->corners.size(), 0);
    for (int f : touched) moved_face[f] = 1;
    auto add = [&](const FaceSet& other, const std::vector<char>* skip) {
      if (other.faces.empty()) return;
      const auto found = collide_sets(moved, other, impl_->corners, positions, skip);
      out.insert(out.end(), found.begin(), found.end());
    };
    add(*impl_->still, impl_->still_skip());
    add(moved, nullptr);
    for (const auto& part : baseline.moving) {
      if (part.stale.empty()) {
        add(*part.set, &moved_face);
        continue;
      }
      std::vector<char> skip = part.stale;
      for (int f : touched) skip[f] = 1;
      add(*part.set, &skip);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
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

CarriedFromInput::CarriedFromInput(const Mesh& mesh,
                                   const std::vector<std::pair<int, int>>& input_pairs, int rings) {
  if (input_pairs.empty()) return;
  std::vector<int> seen(mesh.n_faces(), -1), frontier, next;
  int serial = 0;
  for (std::size_t i = 0; i < input_pairs.size(); ++i)
    for (int side = 0; side < 2; ++side) {
      const int start = side == 0 ? input_pairs[i].first : input_pairs[i].second;
      ++serial;
      frontier.assign(1, start);
      seen[start] = serial;
      for (int ring = 0; ring <= rings; ++ring) {
        next.clear();
        for (int f : frontier) {
          near_[f].emplace_back(static_cast<int>(i), side);
          if (ring == rings) continue;
          for (auto v : mesh.fv_range(FaceHandle(f)))
            for (auto g : mesh.vf_range(v))
              if (seen[g.idx()] != serial) {
                seen[g.idx()] = serial;
                next.push_back(g.idx());
              }
        }
        frontier.swap(next);
      }
    }
}

std::vector<char> CarriedFromInput::operator()(const std::vector<std::pair<int, int>>& pairs) const {
  std::vector<char> carried(pairs.size(), 0);
  if (near_.empty()) return carried;
  auto near_side = [&](int f, int pair, int side) {
    const auto it = near_.find(f);
    return it != near_.end() && std::find(it->second.begin(), it->second.end(),
                                          std::pair{pair, side}) != it->second.end();
  };
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [f, g] = pairs[k];
    const auto it = near_.find(f);
    if (it == near_.end()) continue;
    for (const auto& [pair, side] : it->second)
      if (near_side(g, pair, 1 - side)) {
        carried[k] = 1;
        break;
      }
  }
  return carried;
}

int CarriedFromInput::count(const std::vector<std::pair<int, int>>& pairs) const {
  const auto carried = (*this)(pairs);
  return static_cast<int>(std::count(carried.begin(), carried.end(), 1));
}

}  // namespace sketchbone::deform
