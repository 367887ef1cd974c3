// The held-out judge of the contact cases: CGAL's self-intersection test with exact
// predicates, on OBJ files that sketchbone wrote, independent of sketchbone's own test.
//
//   cgal_pairs rest.obj posed.obj
//
// prints, as JSON on stdout, the face pairs of the posed mesh that meet and that the rest
// mesh (the same faces, unposed) did not have (`new_pairs`), with each pair's faces and
// midpoint (`pairs`, at most 200). Faces that share a corner are neighbours, never a pair, as in
// sketchbone's test. Exit 2 when a file cannot be read or the two differ in their faces.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: cgal_pairs rest.obj posed.obj\n";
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
  std::printf("]}\n");
  return 0;
}
