// The held-out judge of the contact cases: CGAL's self-intersection test with exact
// predicates, on OBJ files that sketchbone wrote, independent of sketchbone's own test.
//
//   cgal_pairs rest.obj posed.obj [resolved.obj]
//
// prints, as JSON on stdout, the face pairs of the posed mesh that meet and that the rest
// mesh (the same faces, unposed) did not have (`new_pairs`), with each pair's faces and
// midpoint (`pairs`, at most 200). Faces that share a corner are neighbours, never a pair, as in
// sketchbone's test. Exit 2 when a file cannot be read or the two differ in their faces.
//
// With resolved.obj (the posed mesh resolved), also the gap the resolution left at the
// contact (`gap`): for each corner of a new pair that the posed mesh carried into another
// part of itself (its winding number there over 1), its distance in the resolved mesh to
// the nearest face of the other side it had passed into: a face that faces it (its normal
// against the vertex's) and has no corner within two edges of it; their count, median,
// 90th percentile and largest, in the mesh's units.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;

struct Obj {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> faces;
};

// The OBJ's vertices and triangles (a polygon fanned from its first corner).
bool read_obj(const std::string& path, Obj& obj) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      if (!(s >> p[0] >> p[1] >> p[2])) return false;
      obj.points.push_back(p);
    } else if (tag == "f") {
      std::vector<int> corner;
      std::string word;
      while (s >> word) corner.push_back(std::stoi(word.substr(0, word.find('/'))) - 1);
      for (std::size_t k = 1; k + 1 < corner.size(); ++k)
        obj.faces.push_back({corner[0], corner[k], corner[k + 1]});
    }
  }
  for (const auto& f : obj.faces)
    for (int v : f)
      if (v < 0 || v >= static_cast<int>(obj.points.size())) return false;
  return true;
}

// Every pair of faces that meet, without the neighbours (a shared corner), as sorted
// index pairs; false when Surface_mesh refused a face (it would make the mesh
// non-manifold), since its face indices would then differ from the file's.
bool pairs(const Obj& obj, std::vector<std::pair<int, int>>& out) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> v;
  for (const auto& p : obj.points) v.push_back(sm.add_vertex({p[0], p[1], p[2]}));
  for (const auto& f : obj.faces)
    if (sm.add_face(v[f[0]], v[f[1]], v[f[2]]) == SurfaceMesh::null_face()) return false;
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> found;
  CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(found));
  for (const auto& [f, g] : found) {
    const int a = static_cast<int>(f.idx()), b = static_cast<int>(g.idx());
    bool shared = false;
    for (int x : obj.faces[a])
      for (int y : obj.faces[b]) shared |= x == y;
    if (!shared) out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  return true;
}

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec along(const Vec& a, const Vec& d, double t) {
  return {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
}

// The distance from p to triangle abc (the closest point by its Voronoi regions, as in
// Ericson's Real-Time Collision Detection, 5.1.5).
double point_triangle(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  auto at = [&](const Vec& q) { return std::sqrt(dot(sub(p, q), sub(p, q))); };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return at(a);
  const Vec bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(along(a, ab, d1 / (d1 - d3)));
  const Vec cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(along(a, ac, d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return at(along(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return at({a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w,
             a[2] + ab[2] * v + ac[2] * w});
}

// The winding number of `mesh` about p (Jacobson et al. 2013: the faces' signed solid
// angles, by Van Oosterom and Strackee's formula, over 4 pi): about 1/2 on its surface, 1
// more inside another part of it.
double winding(const Obj& mesh, const Vec& p) {
  double total = 0;
  for (const auto& f : mesh.faces) {
    const Vec a = sub(mesh.points[f[0]], p), b = sub(mesh.points[f[1]], p),
              c = sub(mesh.points[f[2]], p);
    const double la = std::sqrt(dot(a, a)), lb = std::sqrt(dot(b, b)), lc = std::sqrt(dot(c, c));
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    if (det != 0 || den != 0) total += 2 * std::atan2(det, den);
  }
  return total / (4 * std::numbers::pi);
}

// The corners of `pairs` that `posed` carried into another part of itself (its winding
// number about them over 1), each with its distance at `resolved` to the nearest face with
// no corner within two edges of it: the gap resolving left where it had passed in. Sorted.
std::vector<double> gaps(const Obj& posed, const Obj& mesh,
                         const std::vector<std::pair<int, int>>& pairs) {
  std::vector<std::vector<int>> next(mesh.points.size());
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) next[f[k]].push_back(f[(k + 1) % 3]), next[f[(k + 1) % 3]].push_back(f[k]);
  std::set<int> corners;
  for (const auto& [f, g] : pairs)
    for (int face : {f, g})
      for (int v : mesh.faces[face])
        if (!corners.count(v) && std::abs(winding(posed, posed.points[v])) > 1) corners.insert(v);
  std::vector<std::array<double, 6>> boxes;  // per face: min, max
  for (const auto& f : mesh.faces) {
    std::array<double, 6> b{};
    for (int k = 0; k < 3; ++k) {
      b[k] = std::min({mesh.points[f[0]][k], mesh.points[f[1]][k], mesh.points[f[2]][k]});
      b[3 + k] = std::max({mesh.points[f[0]][k], mesh.points[f[1]][k], mesh.points[f[2]][k]});
    }
    boxes.push_back(b);
  }
  std::vector<double> out;
  std::vector<int> mark(mesh.points.size(), -1);
  // The faces' normals (twice their area) and the vertices' (their faces' sum).
  std::vector<Vec> face_normal, vertex_normal(mesh.points.size(), Vec{0, 0, 0});
  for (const auto& f : mesh.faces) {
    const Vec e1 = sub(mesh.points[f[1]], mesh.points[f[0]]),
              e2 = sub(mesh.points[f[2]], mesh.points[f[0]]);
    face_normal.push_back({e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]});
    for (int v : f)
      for (int k = 0; k < 3; ++k) vertex_normal[v][k] += face_normal.back()[k];
  }
  for (int v : corners) {
    // Its neighbourhood: two edges around it.
    std::vector<int> ring{v};
    mark[v] = v;
    for (int step = 0; step < 2; ++step) {
      const std::size_t n = ring.size();
      for (std::size_t i = 0; i < n; ++i)
        for (int w : next[ring[i]])
          if (mark[w] != v) {
            mark[w] = v;
            ring.push_back(w);
          }
    }
    const Vec& p = mesh.points[v];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const auto& b = boxes[f];
      double d2 = 0;  // to the box
      for (int k = 0; k < 3; ++k) {
        const double e = std::max({b[k] - p[k], 0.0, p[k] - b[3 + k]});
        d2 += e * e;
      }
      if (d2 >= best * best) continue;
      const auto& c = mesh.faces[f];
      if (mark[c[0]] == v || mark[c[1]] == v || mark[c[2]] == v) continue;
      // The other side faces it; its own sheet faces its way.
      if (dot(face_normal[f], vertex_normal[v]) >= 0) continue;
      best = std::min(best, point_triangle(p, mesh.points[c[0]], mesh.points[c[1]],
                                           mesh.points[c[2]]));
    }
    out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: cgal_pairs rest.obj posed.obj [resolved.obj]\n";
    return 2;
  }
  Obj rest, posed;
  if (!read_obj(argv[1], rest) || !read_obj(argv[2], posed) || rest.faces != posed.faces ||
      rest.points.size() != posed.points.size()) {
    std::cerr << "cgal_pairs: cannot read the two meshes, or their faces differ\n";
    return 2;
  }
  std::vector<std::pair<int, int>> at_rest, now;
  if (!pairs(rest, at_rest) || !pairs(posed, now)) {
    std::cerr << "cgal_pairs: the mesh is not manifold\n";
    return 2;
  }
  std::vector<std::pair<int, int>> added;
  std::set_difference(now.begin(), now.end(), at_rest.begin(), at_rest.end(),
                      std::back_inserter(added));
  std::printf("{\"new_pairs\": %zu, \"rest_pairs\": %zu, \"pairs\": [", added.size(),
              at_rest.size());
  for (std::size_t i = 0; i < added.size() && i < 200; ++i) {
    const auto [f, g] = added[i];
    std::array<double, 3> mid{};
    for (int face : {f, g})
      for (int v : posed.faces[face])
        for (int k = 0; k < 3; ++k) mid[k] += posed.points[v][k] / 6;
    std::printf("%s[%d, %d, %.9g, %.9g, %.9g]", i ? ", " : "", f, g, mid[0], mid[1], mid[2]);
  }
  std::printf("]");
  if (argc == 4) {
    Obj resolved;
    if (!read_obj(argv[3], resolved) || resolved.faces != posed.faces ||
        resolved.points.size() != posed.points.size()) {
      std::cerr << "cgal_pairs: cannot read the resolved mesh, or its faces differ\n";
      return 2;
    }
    const auto g = gaps(posed, resolved, added);
    auto quantile = [&](double q) {
      return g.empty() ? 0.0 : g[std::min(g.size() - 1, static_cast<std::size_t>(q * g.size()))];
    };
    std::printf(", \"gap\": {\"count\": %zu, \"median\": %.9g, \"p90\": %.9g, \"max\": %.9g}",
                g.size(), quantile(0.5), quantile(0.9), g.empty() ? 0.0 : g.back());
  }
  std::printf("}\n");
  return 0;
}
