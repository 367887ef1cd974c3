#include "selection/region.h"

#include <algorithm>

namespace sketchbone::selection {

Result<Region> region_between_cuts(const Mesh& mesh, const Cut& a, const Cut& b) {
  std::vector<char> barrier(mesh.n_edges(), 0);
  for (auto h : a.crossed) barrier[mesh.edge_handle(h).idx()] = 1;
  for (auto h : b.crossed) {
    if (barrier[mesh.edge_handle(h).idx()] == 1) {
      return make_error("overlapping_ends",
                        "the two end cuts cross the same edges: draw the second stroke farther "
                        "from the first");
    }
    barrier[mesh.edge_handle(h).idx()] = 2;
  }
  // Label the parts of the surface split along the loops.
  std::vector<int> label(mesh.n_vertices(), -1);
  std::vector<std::size_t> sizes;
  std::vector<VertexHandle> stack;
  auto flood = [&](VertexHandle seed) {
    if (label[seed.idx()] >= 0) return;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    label[seed.idx()] = id;
    stack.push_back(seed);
    while (!stack.empty()) {
      const VertexHandle v = stack.back();
      stack.pop_back();
      ++sizes[id];
      for (auto h : mesh.voh_range(v)) {
        if (barrier[mesh.edge_handle(h).idx()]) continue;
        const VertexHandle w = mesh.to_vertex_handle(h);
        if (label[w.idx()] < 0) {
          label[w.idx()] = id;
          stack.push_back(w);
        }
      }
    }
  };
  // The sides of each loop: from-vertices (non-negative side) and to-vertices.
  auto sides = [&](const Cut& c, int* pos, int* neg) {
    *pos = *neg = -1;
    for (auto h : c.crossed) {
      flood(mesh.from_vertex_handle(h));
      flood(mesh.to_vertex_handle(h));
    }
    auto side_label = [&](bool from) {
      int l = -1;
      for (auto h : c.crossed) {
        const int x = label[(from ? mesh.from_vertex_handle(h) : mesh.to_vertex_handle(h)).idx()];
        if (l < 0) l = x;
        else if (l != x) return -2;  // one side of the loop falls into several parts
      }
      return l;
    };
    *pos = side_label(true);
    *neg = side_label(false);
  };
  int a_pos, a_neg, b_pos, b_neg;
  sides(a, &a_pos, &a_neg);
  sides(b, &b_pos, &b_neg);
  auto not_separated = [] {
    return make_error("region_not_separated",
                      "the end cuts do not cut the limb off the rest of the mesh: draw each "
                      "end stroke straight across the limb, where it is a tube");
  };
  if (a_pos < 0 || a_neg < 0 || b_pos < 0 || b_neg < 0 || a_pos == a_neg || b_pos == b_neg)
    return not_separated();
  // The middle part borders one side of each loop.
  int middle = -1, a_out = -1, b_out = -1;
  for (int sa : {a_pos, a_neg}) {
    for (int sb : {b_pos, b_neg}) {
      if (sa != sb) continue;
      if (middle >= 0) return not_separated();
      middle = sa;
      a_out = sa == a_pos ? a_neg : a_pos;
      b_out = sb == b_pos ? b_neg : b_pos;
    }
  }
  if (middle < 0) {
    return make_error("overlapping_ends",
                      "no part of the surface lies between the two end cuts (they overlap or "
                      "enclose each other): draw the strokes apart, across one limb");
  }
  if (a_out == b_out) return not_separated();
  Region r;
  r.vertex_in.assign(mesh.n_vertices(), 0);
  for (auto v : mesh.vertices()) {
    if (label[v.idx()] == middle) {
      r.vertex_in[v.idx()] = 1;
      r.vertices.push_back(v.idx());
    }
  }
  r.face_in.assign(mesh.n_faces(), 0);
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f))
      if (r.vertex_in[v.idx()]) r.face_in[f.idx()] = 1;
  // Everything connected to the outer side of each loop (unlabelled parts are elsewhere).
  for (auto v : mesh.vertices()) {
    if (mesh.valence(v) == 0) continue;
    flood(v);
  }
  r.beyond_first = sizes[a_out];
  r.beyond_last = sizes[b_out];
  return r;
}

}  // namespace sketchbone::selection
