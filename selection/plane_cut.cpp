#include "selection/plane_cut.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_set>

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

struct Walker {
  const Mesh& mesh;
  const Plane& plane;
  const CutOptions& options;

  bool positive(VertexHandle v) const {  // on the plane counts as positive
    return plane.signed_distance(position(mesh, v)) >= 0;
  }
  bool crossed(HalfedgeHandle h) const {
    return positive(mesh.from_vertex_handle(h)) != positive(mesh.to_vertex_handle(h));
  }
  bool allowed(FaceHandle f) const {
    return !options.face_mask || (f.is_valid() && (*options.face_mask)[f.idx()]);
  }
  // The crossing on h's edge and the normal interpolated there.
  void crossing(HalfedgeHandle h, Vector3d* p, Vector3d* n) const {
    const VertexHandle a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
    const Vector3d pa = position(mesh, a), pb = position(mesh, b);
    const double da = plane.signed_distance(pa), db = plane.signed_distance(pb);
    const double t = (da == db) ? 0.5 : std::clamp(da / (da - db), 0.0, 1.0);
    *p = pa + t * (pb - pa);
    const Vector3d nn = (1 - t) * to_eigen(mesh.normal(a)) + t * to_eigen(mesh.normal(b));
    *n = nn.norm() > 0 ? Vector3d(nn.normalized()) : Vector3d::Zero();
  }
  // The other crossed half-edge of h's face (a crossed triangle has exactly two).
  HalfedgeHandle other_crossed(HalfedgeHandle h) const {
    HalfedgeHandle x = mesh.next_halfedge_handle(h);
    if (crossed(x)) return x;
    x = mesh.next_halfedge_handle(x);
    return x;  // by the strict sign rule this one is crossed
  }
};

struct Walk {
  std::vector<HalfedgeHandle> halfedges;  // crossed, in walk order (each in the face walked)
  std::vector<Vector3d> points, normals;  // their crossings and interpolated normals
  bool hit_boundary = false;
  bool left_region = false;
  bool too_long = false;
};

// Walks from h (a crossed half-edge whose face is walked first) until the loop closes on
// h's edge, a boundary is reached, the face mask is left, or a limit is hit.
Walk walk_from(const Walker& w, HalfedgeHandle h, double* length) {
  Walk walk;
  const Mesh& mesh = w.mesh;
  const EdgeHandle start_edge = mesh.edge_handle(h);
  HalfedgeHandle cur = h;
  Vector3d prev_p, n;
  w.crossing(h, &prev_p, &n);
  const std::size_t limit = mesh.n_edges() + 1;
  while (true) {
    if (!w.allowed(mesh.face_handle(cur))) {
      walk.left_region = true;
      return walk;
    }
    const HalfedgeHandle x = w.other_crossed(cur);
    Vector3d p;
    w.crossing(x, &p, &n);
    *length += (p - prev_p).norm();
    prev_p = p;
    if (mesh.edge_handle(x) == start_edge) return walk;  // closed
    walk.halfedges.push_back(x);
    walk.points.push_back(p);
    walk.normals.push_back(n);
    if ((w.options.max_circumference > 0 && *length > w.options.max_circumference) ||
        (w.options.max_points > 0 && walk.halfedges.size() > w.options.max_points) ||
        walk.halfedges.size() > limit) {
      walk.too_long = true;
      return walk;
    }
    const HalfedgeHandle o = mesh.opposite_halfedge_handle(x);
    if (mesh.is_boundary(o)) {
      walk.hit_boundary = true;
      return walk;
    }
    cur = o;
  }
}

// A crossed half-edge of a face near the anchor, the closest crossing first.
HalfedgeHandle find_start(const Walker& w, FaceHandle anchor_face, const Vector3d& anchor) {
  const Mesh& mesh = w.mesh;
  std::vector<FaceHandle> ring{anchor_face}, next;
  std::unordered_set<int> seen{anchor_face.idx()};
  for (int r = 0; r <= w.options.search_rings; ++r) {
    HalfedgeHandle best;
    double best_d = std::numeric_limits<double>::infinity();
    for (auto f : ring) {
      for (auto h : mesh.fh_range(f)) {
        if (!w.crossed(h)) continue;
        Vector3d p, n;
        w.crossing(h, &p, &n);
        const double d = (p - anchor).norm();
        if (d < best_d) {
          best_d = d;
          best = h;
        }
      }
    }
    if (best.is_valid()) return best;
    next.clear();
    for (auto f : ring)
      for (auto g : mesh.ff_range(f))
        if (seen.insert(g.idx()).second) next.push_back(g);
    ring.swap(next);
  }
  return HalfedgeHandle();
}

void reverse_polygon(const Plane& plane, Cut& cut) {
  std::reverse(cut.polygon.begin(), cut.polygon.end());
  std::reverse(cut.crossed.begin(), cut.crossed.end());
  std::reverse(cut.point_normals.begin(), cut.point_normals.end());
  describe_cut(plane, cut);
}

}  // namespace

void flip_cut(const Mesh& mesh, Plane& plane, Cut& cut) {
  plane.normal = -plane.normal;
  for (auto& h : cut.crossed) h = mesh.opposite_halfedge_handle(h);  // still + to - side
  reverse_polygon(plane, cut);  // counter-clockwise about the new normal
}

std::pair<Vector3d, Vector3d> plane_basis(const Vector3d& normal) {
  const Vector3d seed = std::abs(normal.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d u = normal.cross(seed).normalized();
  return {u, normal.cross(u)};
}

namespace {

// The centroid of a bent (crescent-shaped) cut can fall outside it, and outside the limb.
// Then the centre is the middle of the span inside the cut, nearest the centroid, of the
// line through the centroid across the cut's narrow side (its minor principal axis).
Vector3d inner_centre(const Plane& plane, const Cut& cut) {
  const std::size_t n = cut.polygon.size();
  if (!cut.closed || n < 3) return cut.centroid;
  const auto [u, v] = plane_basis(plane.normal);
  std::vector<Eigen::Vector2d> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d d = cut.polygon[i] - cut.centroid;
    q[i] = {d.dot(u), d.dot(v)};
  }
  bool inside = false;  // even-odd rule for the centroid, now the origin
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    if ((q[i].y() > 0) != (q[j].y() > 0) &&
        0 < q[j].x() + (q[i].x() - q[j].x()) * (0 - q[j].y()) / (q[i].y() - q[j].y()))
      inside = !inside;
  if (inside) return cut.centroid;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : q) mean += p;
  mean /= static_cast<double>(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : q) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d m = eig.eigenvectors().col(0);  // smallest eigenvalue first
  // Where the line t m crosses the polygon's edges, in order: spans between the crossings
  // alternate inside and outside, starting outside.
  std::vector<double> ts;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = q[i], b = q[(i + 1) % n], e = b - a;
    const double den = m.x() * (-e.y()) - m.y() * (-e.x());
    if (std::abs(den) < 1e-300) continue;
    const double t = (a.x() * (-e.y()) - a.y() * (-e.x())) / den;  // a + s e = t m
    const double s = (m.x() * a.y() - m.y() * a.x()) / den;
    if (s >= 0 && s < 1) ts.push_back(t);
  }
  std::sort(ts.begin(), ts.end());
  double best = std::numeric_limits<double>::infinity(), mid_best = 0;
  for (std::size_t k = 0; k + 1 < ts.size(); k += 2) {
    const double mid = 0.5 * (ts[k] + ts[k + 1]);
    if (std::abs(mid) < best) best = std::abs(mid), mid_best = mid;
  }
  if (!std::isfinite(best)) return cut.centroid;
  return cut.centroid + mid_best * (m.x() * u + m.y() * v);
}

}  // namespace

double cut_obliqueness(const Plane& plane, const Cut& cut) {
  double sum = 0, length = 0;
  const std::size_t segs = std::min(cut.segment_normals.size(), cut.segment_lengths.size());
  for (std::size_t i = 0; i < segs; ++i) {
    sum += cut.segment_lengths[i] * std::abs(cut.segment_normals[i].dot(plane.normal));
    length += cut.segment_lengths[i];
  }
  return length > 0 ? sum / length : 0;
}

double describe_cut(const Plane& plane, Cut& cut) {
  const auto& poly = cut.polygon;
  const std::size_t n = poly.size();
  cut.segment_lengths.clear();
  cut.segment_normals.clear();
  cut.circumference = 0;
  const std::size_t segs = cut.closed ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t i = 0; i < segs; ++i) {
    const double l = (poly[(i + 1) % n] - poly[i]).norm();
    cut.segment_lengths.push_back(l);
    cut.circumference += l;
    if (cut.point_normals.size() == n) {
      const Vector3d m = cut.point_normals[i] + cut.point_normals[(i + 1) % n];
      cut.segment_normals.push_back(m.norm() > 0 ? Vector3d(m.normalized()) : Vector3d::Zero());
    }
  }
  // Shoelace in the plane's basis, relative to the first point for accuracy.
  const auto [u, v] = plane_basis(plane.normal);
  double a2 = 0, cx = 0, cy = 0;
  if (n >= 3) {
    const Vector3d o = poly[0];
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3d p = poly[i] - o, q = poly[(i + 1) % n] - o;
      const double px = p.dot(u), py = p.dot(v), qx = q.dot(u), qy = q.dot(v);
      const double c = px * qy - qx * py;
      a2 += c;
      cx += (px + qx) * c;
      cy += (py + qy) * c;
    }
    if (std::abs(a2) > 1e-14 * cut.circumference * cut.circumference) {
      cut.centroid = o + (cx / (3 * a2)) * u + (cy / (3 * a2)) * v;
    } else {
      a2 = 0;
    }
  }
  if (a2 == 0) {
    Vector3d mean = Vector3d::Zero();
    for (const auto& p : poly) mean += p;
    cut.centroid = n ? Vector3d(mean / static_cast<double>(n)) : plane.point;
  }
  const double signed_area = 0.5 * a2;
  cut.area = std::abs(signed_area);
  double perimeter = cut.circumference;
  if (!cut.closed && n >= 2) perimeter += (poly.back() - poly.front()).norm();
  cut.form_factor = perimeter > 0 ? 4 * std::numbers::pi * cut.area / (perimeter * perimeter) : 0;
  // Centroid exactly on the plane (the crossings are, up to rounding).
  cut.centroid -= plane.signed_distance(cut.centroid) * plane.normal;
  cut.centre = inner_centre(plane, cut);
  return signed_area;
}

Result<Cut> cut_mesh(const Mesh& mesh, const Plane& plane, FaceHandle anchor_face,
                     const Vector3d& anchor, const CutOptions& options) {
  assert(std::abs(plane.normal.norm() - 1) < 1e-9 && "plane normal must be unit");
  const Walker w{mesh, plane, options};
  const HalfedgeHandle start = find_start(w, anchor_face, anchor);
  if (!start.is_valid()) {
    return make_error("no_cut", "the plane does not cross the surface at its anchor");
  }
  double length = 0;
  Walk fwd = walk_from(w, start, &length);
  Walk bwd;
  if (fwd.hit_boundary) {
    // Open cut: walk the other way from the start and join the two halves.
    const HalfedgeHandle o = mesh.opposite_halfedge_handle(start);
    if (!mesh.is_boundary(o))
      bwd = walk_from(w, o, &length);
    else
      bwd.hit_boundary = true;
  }
  if (fwd.left_region || bwd.left_region)
    return make_error("cut_leaves_region", "the cut leaves the allowed region");
  if (fwd.too_long || bwd.too_long)
    return make_error("cut_too_long", "the cut is longer than allowed");

  Cut cut;
  cut.closed = !fwd.hit_boundary;
  auto add = [&](HalfedgeHandle h, const Vector3d& p, const Vector3d& n) {
    // Store the half-edge that runs from the non-negative to the negative side.
    cut.crossed.push_back(
        w.positive(mesh.from_vertex_handle(h)) ? h : mesh.opposite_halfedge_handle(h));
    cut.polygon.push_back(p);
    cut.point_normals.push_back(n);
  };
  const std::size_t n = bwd.halfedges.size() + 1 + fwd.halfedges.size();
  cut.crossed.reserve(n);
  cut.polygon.reserve(n);
  cut.point_normals.reserve(n);
  for (std::size_t i = bwd.halfedges.size(); i-- > 0;)
    add(bwd.halfedges[i], bwd.points[i], bwd.normals[i]);
  Vector3d p0, n0;
  w.crossing(start, &p0, &n0);
  add(start, p0, n0);
  for (std::size_t i = 0; i < fwd.halfedges.size(); ++i)
    add(fwd.halfedges[i], fwd.points[i], fwd.normals[i]);
  // Counter-clockwise about the normal.
  if (describe_cut(plane, cut) < 0) reverse_polygon(plane, cut);
  return cut;
}

}  // namespace sketchbone::selection
