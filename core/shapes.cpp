#include "core/shapes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "core/geometry.h"

namespace sketchbone {

namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------
// Swept tubes

struct Frame {
  Vector3d point, tangent, normal, binormal;
};

// Rotation-minimising frames along a sampled curve (double reflection, Wang et al. 2008).
std::vector<Frame> rotation_minimising_frames(const std::vector<Vector3d>& pts) {
  const std::size_t n = pts.size();
  std::vector<Frame> frames(n);
  auto tangent = [&](std::size_t i) {
    const Vector3d d = (i + 1 < n ? pts[i + 1] : pts[i]) - (i > 0 ? pts[i - 1] : pts[i]);
    return Vector3d(d.normalized());
  };
  Vector3d t0 = tangent(0);
  Vector3d seed = std::abs(t0.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  Vector3d r0 = (seed - seed.dot(t0) * t0).normalized();
  frames[0] = {pts[0], t0, r0, t0.cross(r0)};
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vector3d v1 = pts[i + 1] - pts[i];
    const double c1 = v1.squaredNorm();
    const Vector3d& ri = frames[i].normal;
    const Vector3d& ti = frames[i].tangent;
    const Vector3d rl = ri - (2 / c1) * v1.dot(ri) * v1;
    const Vector3d tl = ti - (2 / c1) * v1.dot(ti) * v1;
    const Vector3d t1 = tangent(i + 1);
    const Vector3d v2 = t1 - tl;
    const double c2 = v2.squaredNorm();
    Vector3d r1 = c2 > 1e-30 ? Vector3d(rl - (2 / c2) * v2.dot(rl) * v2) : rl;
    r1 = (r1 - r1.dot(t1) * t1).normalized();
    frames[i + 1] = {pts[i + 1], t1, r1, t1.cross(r1)};
  }
  return frames;
}

enum class EndCap { kFlat, kApex };

// Sweeps rings around a centreline; radius(s, theta) with s the ring index fraction.
// The first ring's cap is flat; the last is flat or closes to an apex point.
struct TubeSpec {
  std::vector<Vector3d> centreline;  // one point per ring
  std::function<double(int ring, double theta)> radius;
  int segments = 32;
  EndCap end_cap = EndCap::kFlat;
  Vector3d apex = Vector3d::Zero();  // for kApex
};

Mesh sweep_tube(const TubeSpec& spec) {
  const auto frames = rotation_minimising_frames(spec.centreline);
  const int rings = static_cast<int>(frames.size());
  const int segs = spec.segments;
  std::vector<Vector3d> verts;
  std::vector<std::vector<int>> faces;
  auto ring_vertex = [&](int ring, int seg) { return ring * segs + (seg % segs); };
  for (int r = 0; r < rings; ++r) {
    for (int k = 0; k < segs; ++k) {
      const double theta = 2 * kPi * k / segs;
      const Frame& f = frames[r];
      const double rad = spec.radius(r, theta);
      verts.push_back(f.point + rad * (std::cos(theta) * f.normal + std::sin(theta) * f.binormal));
    }
  }
  // Lateral surface: outward orientation given that (normal, binormal, tangent) is right-handed.
  for (int r = 0; r + 1 < rings; ++r) {
    for (int k = 0; k < segs; ++k) {
      const int a = ring_vertex(r, k), b = ring_vertex(r, k + 1);
      const int c = ring_vertex(r + 1, k + 1), d = ring_vertex(r + 1, k);
      faces.push_back({a, b, c});
      faces.push_back({a, c, d});
    }
  }
  // A flat cap of concentric rings, so its triangles keep a sensible shape.
  auto flat_cap = [&](int ring, bool at_start) {
    const Frame& f = frames[ring];
    double mean_r = 0;
    for (int k = 0; k < segs; ++k) mean_r += (verts[ring_vertex(ring, k)] - f.point).norm();
    mean_r /= segs;
    const double edge = 2 * kPi * mean_r / segs;
    const int inner_rings = std::max(1, static_cast<int>(std::round(mean_r / edge)) - 1);
    std::vector<int> prev(segs);
    for (int k = 0; k < segs; ++k) prev[k] = ring_vertex(ring, k);
    for (int q = 1; q <= inner_rings; ++q) {
      const double scale = 1.0 - static_cast<double>(q) / (inner_rings + 1);
      std::vector<int> cur(segs);
      for (int k = 0; k < segs; ++k) {
        cur[k] = static_cast<int>(verts.size());
        verts.push_back(f.point + scale * (verts[ring_vertex(ring, k)] - f.point));
      }
      for (int k = 0; k < segs; ++k) {
        const int a = prev[k], b = prev[(k + 1) % segs], c = cur[(k + 1) % segs], d = cur[k];
        if (at_start) {
          faces.push_back({a, c, b});
          faces.push_back({a, d, c});
        } else {
          faces.push_back({a, b, c});
          faces.push_back({a, c, d});
        }
      }
      prev = cur;
    }
    const int centre = static_cast<int>(verts.size());
    verts.push_back(f.point);
    for (int k = 0; k < segs; ++k) {
      if (at_start)
        faces.push_back({prev[k], centre, prev[(k + 1) % segs]});
      else
        faces.push_back({prev[k], prev[(k + 1) % segs], centre});
    }
  };
  flat_cap(0, true);
  if (spec.end_cap == EndCap::kFlat) {
    flat_cap(rings - 1, false);
  } else {
    const int apex = static_cast<int>(verts.size());
    verts.push_back(spec.apex);
    for (int k = 0; k < segs; ++k)
      faces.push_back({ring_vertex(rings - 1, k), ring_vertex(rings - 1, k + 1), apex});
  }
  auto built = mesh_from_triangles(verts, faces);
  assert(built.ok() && built->report.dropped_non_manifold == 0 && "swept tube is manifold");
  return std::move(built).value().mesh;
}

// Segments around and rings along so that triangles are about equilateral and the
// whole tube has about target_faces faces.
void tube_resolution(double radius, double length, int target_faces, int* segments, int* rings) {
  // faces ~ 2*segs*rings + caps (~ 2*segs*segs/(2*pi) each); rings = segs*length/(2*pi*r)
  const double ratio = length / (2 * kPi * radius);
  const double per_seg2 = 2 * ratio + 2.0 / kPi;
  int segs = static_cast<int>(std::round(std::sqrt(std::max(target_faces, 24) / per_seg2)));
  segs = std::max(segs, 8);
  *segments = segs;
  *rings = std::max(2, static_cast<int>(std::round(segs * ratio)) + 1);
}

std::vector<Vector3d> line_points(const Vector3d& a, const Vector3d& b, int n) {
  std::vector<Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.push_back(a + (b - a) * (static_cast<double>(i) / (n - 1)));
  return pts;
}

// ---------------------------------------------------------------------------------------
// Implicit shapes: smooth union of tapered capsules, marching tetrahedra.

struct Capsule {
  Vector3d a, b;
  double ra, rb;
};

double smooth_min(double a, double b, double k) {
  // Polynomial smooth minimum (Quilez); k is the blend width.
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b * (1 - h) + a * h - k * h * (1 - h);
}

struct ImplicitShape {
  std::vector<Capsule> capsules;
  double blend = 0.05;

  double operator()(const Vector3d& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& c : capsules) {
      const double t = segment_parameter(p, c.a, c.b);
      const double di = (p - (c.a + t * (c.b - c.a))).norm() - (c.ra + t * (c.rb - c.ra));
      d = std::isinf(d) ? di : smooth_min(d, di, blend);
    }
    return d;
  }
  Vector3d gradient(const Vector3d& p, double h) const {
    Vector3d g;
    for (int i = 0; i < 3; ++i) {
      Vector3d e = Vector3d::Zero();
      e[i] = h;
      g[i] = ((*this)(p + e) - (*this)(p - e)) / (2 * h);
    }
    return g;
  }
  double surface_area_estimate() const {
    double a = 0;
    for (const auto& c : capsules) {
      const double r = 0.5 * (c.ra + c.rb);
      a += 2 * kPi * r * (c.b - c.a).norm();
    }
    return a;
  }
};

Vector3d project_to_surface(const ImplicitShape& f, Vector3d p, double h) {
  for (int it = 0; it < 3; ++it) {
    const double v = f(p);
    const Vector3d g = f.gradient(p, h);
    const double g2 = g.squaredNorm();
    if (g2 < 1e-20) break;
    p -= (v / g2) * g;
  }
  return p;
}

Mesh polygonise(const ImplicitShape& f, int target_faces) {
  Vector3d lo = Vector3d::Constant(1e30), hi = Vector3d::Constant(-1e30);
  for (const auto& c : f.capsules) {
    const double r = std::max(c.ra, c.rb);
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Vector3d::Constant(r));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Vector3d::Constant(r));
  }
  // Marching tetrahedra make about 9.6 triangles per h^2 of surface area (measured).
  const double h = std::sqrt(9.6 * f.surface_area_estimate() / std::max(target_faces, 100));
  lo -= Vector3d::Constant(2 * h);
  hi += Vector3d::Constant(2 * h);
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>();
  const std::int64_t nx = n.x() + 1, ny = n.y() + 1;
  auto grid_id = [&](int i, int j, int k) {
    return i + nx * (j + ny * static_cast<std::int64_t>(k));
  };
  auto grid_point = [&](int i, int j, int k) { return Vector3d(lo + h * Vector3d(i, j, k)); };

  std::vector<Vector3d> verts;
  std::vector<std::vector<int>> faces;
  std::unordered_map<std::int64_t, int> edge_vertex;  // key: lower id * stride + higher id
  const std::int64_t stride = nx * ny * (n.z() + 1);

  constexpr int kBlock = 8;
  std::vector<double> values((kBlock + 1) * (kBlock + 1) * (kBlock + 1));
  auto local = [](int i, int j, int k) { return i + (kBlock + 1) * (j + (kBlock + 1) * k); };
  // Freudenthal split of the cube into 6 tetrahedra along the 0-7 diagonal; corners are
  // bits (x=1, y=2, z=4), so neighbouring cubes agree on every shared face.
  static constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                      {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

  for (int bk = 0; bk < n.z(); bk += kBlock)
    for (int bj = 0; bj < n.y(); bj += kBlock)
      for (int bi = 0; bi < n.x(); bi += kBlock) {
        const int ei = std::min(kBlock, n.x() - bi), ej = std::min(kBlock, n.y() - bj),
                  ek = std::min(kBlock, n.z() - bk);
        const Vector3d centre = grid_point(bi, bj, bk) + 0.5 * h * Vector3d(ei, ej, ek);
        const double half_diag = 0.5 * h * Vector3d(ei, ej, ek).norm();
        // The field is about a distance (1-Lipschitz): skip blocks far from the surface.
        if (std::abs(f(centre)) > 1.5 * half_diag + h) continue;
        for (int k = 0; k <= ek; ++k)
          for (int j = 0; j <= ej; ++j)
            for (int i = 0; i <= ei; ++i) {
              double v = f(grid_point(bi + i, bj + j, bk + k));
              if (std::abs(v) < 1e-12 * h) v = 1e-12 * h;  // keep the level set off grid points
              values[local(i, j, k)] = v;
            }
        for (int k = 0; k < ek; ++k)
          for (int j = 0; j < ej; ++j)
            for (int i = 0; i < ei; ++i) {
              double cv[8];
              std::int64_t cid[8];
              Vector3d cp[8];
              bool any_in = false, any_out = false;
              for (int c = 0; c < 8; ++c) {
                const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
                cv[c] = values[local(i + di, j + dj, k + dk)];
                cid[c] = grid_id(bi + i + di, bj + j + dj, bk + k + dk);
                cp[c] = grid_point(bi + i + di, bj + j + dj, bk + k + dk);
                (cv[c] < 0 ? any_in : any_out) = true;
              }
              if (!any_in || !any_out) continue;
              auto crossing = [&](int c0, int c1) {
                std::int64_t a = cid[c0], b = cid[c1];
                int ca = c0, cb = c1;
                if (a > b) {
                  std::swap(a, b);
                  std::swap(ca, cb);
                }
                const auto [it, inserted] =
                    edge_vertex.try_emplace(a * stride + b, static_cast<int>(verts.size()));
                if (inserted) {
                  const double t = cv[ca] / (cv[ca] - cv[cb]);
                  verts.push_back(cp[ca] + t * (cp[cb] - cp[ca]));
                }
                return it->second;
              };
              for (const auto& tet : kTets) {
                int in[4], out[4], ni = 0, no = 0;
                for (int q = 0; q < 4; ++q) (cv[tet[q]] < 0 ? in[ni++] : out[no++]) = tet[q];
                if (ni == 0 || no == 0) continue;
                std::vector<std::vector<int>> polys;
                if (ni == 1 || no == 1) {
                  const int lone = ni == 1 ? in[0] : out[0];
                  const int* others = ni == 1 ? out : in;
                  polys.push_back({crossing(lone, others[0]), crossing(lone, others[1]),
                                   crossing(lone, others[2])});
                } else {
                  const int q0 = crossing(in[0], out[0]), q1 = crossing(in[0], out[1]);
                  const int q2 = crossing(in[1], out[1]), q3 = crossing(in[1], out[0]);
                  polys.push_back({q0, q1, q2});
                  polys.push_back({q0, q2, q3});
                }
                // Orient each triangle so that its normal points from inside to outside.
                Vector3d inside = Vector3d::Zero(), outside = Vector3d::Zero();
                for (int q = 0; q < ni; ++q) inside += cp[in[q]] / ni;
                for (int q = 0; q < no; ++q) outside += cp[out[q]] / no;
                for (auto& t : polys) {
                  const Vector3d nrm = (verts[t[1]] - verts[t[0]]).cross(verts[t[2]] - verts[t[0]]);
                  if (nrm.dot(outside - inside) < 0) std::swap(t[1], t[2]);
                  faces.push_back(t);
                }
              }
            }
      }
  // At coarse resolutions a part thinner than the grid (a tail's tip) can break off: keep
  // the largest component so the shape stays one closed surface.
  {
    std::vector<int> parent(verts.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::function<int(int)> find = [&](int x) {
      return parent[x] == x ? x : parent[x] = find(parent[x]);
    };
    for (const auto& t : faces) parent[find(t[0])] = find(t[1]), parent[find(t[1])] = find(t[2]);
    std::unordered_map<int, std::size_t> size;
    for (const auto& t : faces) ++size[find(t[0])];
    int largest = -1;
    for (const auto& [root, count] : size)
      if (largest < 0 || count > size[largest]) largest = root;
    std::vector<int> remap(verts.size(), -1);
    std::vector<Vector3d> kept_verts;
    std::vector<std::vector<int>> kept_faces;
    for (auto t : faces) {
      if (find(t[0]) != largest) continue;
      for (int& v : t) {
        if (remap[v] < 0) {
          remap[v] = static_cast<int>(kept_verts.size());
          kept_verts.push_back(verts[v]);
        }
        v = remap[v];
      }
      kept_faces.push_back(t);
    }
    verts.swap(kept_verts);
    faces.swap(kept_faces);
  }
  auto built = mesh_from_triangles(verts, faces);
  assert(built.ok() && "marching tetrahedra output is a mesh");
  Mesh mesh = std::move(built).value().mesh;

  // Tangential relaxation with projection onto the surface: marching tetrahedra leave
  // slivers where the surface passes near grid points.
  std::vector<Vector3d> next(mesh.n_vertices());
  for (int iteration = 0; iteration < 3; ++iteration) {
    for (auto v : mesh.vertices()) {
      Vector3d avg = Vector3d::Zero();
      int count = 0;
      for (auto w : mesh.vv_range(v)) {
        avg += position(mesh, w);
        ++count;
      }
      const Vector3d p = position(mesh, v);
      next[v.idx()] =
          project_to_surface(f, count ? Vector3d(0.5 * p + 0.5 * avg / count) : p, 0.25 * h);
    }
    // Keep a move only if no incident triangle flips or collapses.
    for (auto v : mesh.vertices()) {
      const Mesh::Point old = mesh.point(v);
      mesh.set_point(v, to_point(next[v.idx()]));
      bool good = true;
      for (auto fh : mesh.vf_range(v)) {
        auto hh = mesh.halfedge_handle(fh);
        const Vector3d a = position(mesh, mesh.from_vertex_handle(hh));
        const Vector3d b = position(mesh, mesh.to_vertex_handle(hh));
        const Vector3d c = position(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(hh)));
        const Vector3d nrm = (b - a).cross(c - a);
        if (nrm.norm() < 1e-12 * h * h || nrm.dot(to_eigen(mesh.normal(fh))) <= 0) {
          good = false;
          break;
        }
      }
      if (!good) mesh.set_point(v, old);
    }
    update_normals(mesh);
  }
  return mesh;
}

Limb limb_from_capsules(std::string name, const std::vector<Capsule>& chain) {
  Limb limb;
  limb.name = std::move(name);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    if (i == 0) {
      limb.axis.push_back(chain[i].a);
      limb.radius.push_back(chain[i].ra);
    }
    limb.axis.push_back(chain[i].b);
    limb.radius.push_back(chain[i].rb);
  }
  return limb;
}

}  // namespace

// -----------------------------------------------------------------------------------------
// Limb

double Limb::length() const {
  double l = 0;
  for (std::size_t i = 1; i < axis.size(); ++i) l += (axis[i] - axis[i - 1]).norm();
  return l;
}

namespace {
// Segment index and fraction at arc length s.
std::pair<std::size_t, double> locate(const Limb& limb, double s) {
  s = std::max(0.0, s);
  for (std::size_t i = 1; i < limb.axis.size(); ++i) {
    const double seg = (limb.axis[i] - limb.axis[i - 1]).norm();
    if (s <= seg || i + 1 == limb.axis.size()) return {i - 1, seg > 0 ? std::min(1.0, s / seg) : 0};
    s -= seg;
  }
  return {0, 0};
}
}  // namespace

Eigen::Vector3d Limb::point_at(double s) const {
  const auto [i, t] = locate(*this, s);
  return axis[i] + t * (axis[i + 1] - axis[i]);
}

Eigen::Vector3d Limb::tangent_at(double s) const {
  const auto [i, t] = locate(*this, s);
  return (axis[i + 1] - axis[i]).normalized();
}

double Limb::radius_at(double s) const {
  const auto [i, t] = locate(*this, s);
  return radius[i] + t * (radius[i + 1] - radius[i]);
}

double Limb::distance_to_axis(const Eigen::Vector3d& p, double* s_closest) const {
  double best = std::numeric_limits<double>::infinity(), best_s = 0, s0 = 0;
  for (std::size_t i = 1; i < axis.size(); ++i) {
    const double t = segment_parameter(p, axis[i - 1], axis[i]);
    const double d = (p - (axis[i - 1] + t * (axis[i] - axis[i - 1]))).norm();
    const double len = (axis[i] - axis[i - 1]).norm();
    if (d < best) {
      best = d;
      best_s = s0 + t * len;
    }
    s0 += len;
  }
  if (s_closest) *s_closest = best_s;
  return best;
}

const Limb* Shape::limb(const std::string& limb_name) const {
  for (const auto& l : limbs)
    if (l.name == limb_name) return &l;
  return nullptr;
}

// -----------------------------------------------------------------------------------------
// Tubes

Shape make_cylinder(double radius, double length, const ShapeOptions& options) {
  int segs = 0, rings = 0;
  tube_resolution(radius, length, options.target_faces, &segs, &rings);
  TubeSpec spec;
  spec.centreline = line_points(Vector3d::Zero(), Vector3d(0, length, 0), rings);
  spec.radius = [radius](int, double) { return radius; };
  spec.segments = segs;
  Shape s{"cylinder", sweep_tube(spec), {}};
  s.limbs.push_back({"axis", {Vector3d::Zero(), Vector3d(0, length, 0)}, {radius, radius}});
  return s;
}

Shape make_cone(double base_radius, double height, const ShapeOptions& options) {
  int segs = 0, rings = 0;
  const double slant = std::hypot(base_radius, height);
  tube_resolution(0.5 * base_radius, slant, options.target_faces, &segs, &rings);
  TubeSpec spec;
  // The last ring sits one ring spacing below the apex, which closes the cone.
  const double top = height * (1.0 - 1.0 / rings);
  spec.centreline = line_points(Vector3d::Zero(), Vector3d(0, top, 0), rings);
  spec.radius = [=](int ring, double) {
    const double y = top * ring / (rings - 1);
    return base_radius * (1 - y / height);
  };
  spec.segments = segs;
  spec.end_cap = EndCap::kApex;
  spec.apex = Vector3d(0, height, 0);
  Shape s{"cone", sweep_tube(spec), {}};
  s.limbs.push_back({"axis", {Vector3d::Zero(), Vector3d(0, height, 0)}, {base_radius, 0.0}});
  return s;
}

Shape make_bent_tube(double radius, double bend_radius, double bend_angle_deg, double straight,
                     const ShapeOptions& options) {
  const double angle = bend_angle_deg * kPi / 180;
  const double arc = bend_radius * angle;
  const double length = 2 * straight + arc;
  int segs = 0, rings = 0;
  tube_resolution(radius, length, options.target_faces, &segs, &rings);
  // Axis: up +y for `straight`, then an arc bending toward +x, then straight again.
  auto axis_point = [&](double s) -> Vector3d {
    if (s <= straight) return {0, s, 0};
    const Vector3d centre(bend_radius, straight, 0);
    if (s <= straight + arc) {
      const double phi = (s - straight) / bend_radius;
      return centre + bend_radius * Vector3d(-std::cos(phi), std::sin(phi), 0);
    }
    const Vector3d end = centre + bend_radius * Vector3d(-std::cos(angle), std::sin(angle), 0);
    const Vector3d dir(std::sin(angle), std::cos(angle), 0);
    return end + (s - straight - arc) * dir;
  };
  TubeSpec spec;
  for (int r = 0; r < rings; ++r) spec.centreline.push_back(axis_point(length * r / (rings - 1)));
  spec.radius = [radius](int, double) { return radius; };
  spec.segments = segs;
  Shape s{"bent_tube", sweep_tube(spec), {}};
  Limb limb{"axis", {}, {}};
  const int samples = 256;
  for (int i = 0; i <= samples; ++i) {
    limb.axis.push_back(axis_point(length * i / samples));
    limb.radius.push_back(radius);
  }
  s.limbs.push_back(limb);
  return s;
}

Shape make_bump_cylinder(double radius, double length, double bump_height,
                         const ShapeOptions& options) {
  int segs = 0, rings = 0;
  tube_resolution(radius, length, options.target_faces, &segs, &rings);
  TubeSpec spec;
  spec.centreline = line_points(Vector3d::Zero(), Vector3d(0, length, 0), rings);
  // The frame's normal at the start is +z for a +y axis (see rotation_minimising_frames),
  // so theta = 0 is the +z side.
  const double sigma_s = 0.08 * length, sigma_t = 0.45;
  spec.radius = [=](int ring, double theta) {
    const double y = length * ring / (rings - 1);
    const double dt = std::remainder(theta, 2 * kPi);
    const double ds = y - 0.5 * length;
    return radius + bump_height * std::exp(-0.5 * (ds * ds / (sigma_s * sigma_s) +
                                                   dt * dt / (sigma_t * sigma_t)));
  };
  spec.segments = segs;
  Shape s{"bump_cylinder", sweep_tube(spec), {}};
  s.limbs.push_back({"axis", {Vector3d::Zero(), Vector3d(0, length, 0)}, {radius, radius}});
  return s;
}

Shape make_sphere(double radius, int subdivisions) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                             {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                             {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::vector<int>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::int64_t, int> mid;
    auto midpoint = [&](int a, int b) {
      const std::int64_t key = std::min(a, b) * 1000000007LL + std::max(a, b);
      auto [it, inserted] = mid.try_emplace(key, static_cast<int>(v.size()));
      if (inserted) v.push_back((v[a] + v[b]).normalized());
      return it->second;
    };
    std::vector<std::vector<int>> next;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  for (auto& p : v) p *= radius;
  auto built = mesh_from_triangles(v, f);
  assert(built.ok());
  return Shape{"sphere", std::move(built).value().mesh, {}};
}

// -----------------------------------------------------------------------------------------
// Implicit shapes

Shape make_star(const ShapeOptions& options) {
  ImplicitShape f;
  f.blend = 0.08;
  Shape s{"star", {}, {}};
  for (int i = 0; i < 3; ++i) {
    const double a = kPi / 2 + i * 2 * kPi / 3;
    const Vector3d dir(std::cos(a), std::sin(a), 0);
    const Capsule c{Vector3d::Zero(), 1.6 * dir, 0.32, 0.16};
    f.capsules.push_back(c);
    s.limbs.push_back(limb_from_capsules("prong" + std::to_string(i), {c}));
  }
  s.mesh = polygonise(f, options.target_faces);
  return s;
}

Shape make_creature(const ShapeOptions& options) {
  ImplicitShape f;
  f.blend = 0.06;
  Shape s{"creature", {}, {}};
  const Capsule body{{-0.85, 1.0, 0}, {0.85, 1.0, 0}, 0.34, 0.34};
  f.capsules.push_back(body);
  const double leg_r = 0.11;
  auto leg = [&](const char* name, double x, double z) {
    const Capsule c{{x, 0.95, z}, {x, 0.13, z}, leg_r, leg_r * 0.9};
    f.capsules.push_back(c);
    s.limbs.push_back(limb_from_capsules(name, {c}));
  };
  leg("front_left_leg", 0.58, 0.2);
  leg("front_right_leg", 0.58, -0.2);
  leg("hind_left_leg", -0.58, 0.2);
  leg("hind_right_leg", -0.58, -0.2);
  const Capsule neck{{0.78, 1.2, 0}, {1.25, 1.9, 0}, 0.13, 0.11};
  const Capsule head{{1.25, 1.95, 0}, {1.62, 1.9, 0}, 0.17, 0.11};
  f.capsules.push_back(neck);
  f.capsules.push_back(head);
  s.limbs.push_back(limb_from_capsules("neck", {neck}));
  const Capsule tail{{-0.9, 1.08, 0}, {-1.75, 1.35, 0}, 0.1, 0.05};
  f.capsules.push_back(tail);
  s.limbs.push_back(limb_from_capsules("tail", {tail}));
  s.mesh = polygonise(f, options.target_faces);
  return s;
}

std::vector<std::string> builtin_shape_names() {
  return {"creature", "cylinder", "cone", "bent_tube", "bump_cylinder", "star", "sphere"};
}

Result<Shape> make_builtin(const std::string& name, const ShapeOptions& options) {
  if (name == "creature") return make_creature(options);
  if (name == "cylinder") return make_cylinder(0.25, 2.0, options);
  if (name == "cone") return make_cone(0.5, 1.5, options);
  if (name == "bent_tube") return make_bent_tube(0.2, 0.8, 90, 0.6, options);
  if (name == "bump_cylinder") return make_bump_cylinder(0.25, 2.0, 0.12, options);
  if (name == "star") return make_star(options);
  if (name == "sphere") {
    int sub = 0;
    while (20 * (1 << (2 * (sub + 1))) <= options.target_faces) ++sub;
    return make_sphere(1.0, sub);
  }
  std::string names;
  for (const auto& n : builtin_shape_names()) names += (names.empty() ? "" : ", ") + n;
  return make_error("unknown_builtin",
                    "no bundled shape is called '" + name + "': use one of " + names);
}

}  // namespace sketchbone
