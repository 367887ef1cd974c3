#include "selection/region.h"

#include <algorithm>
#include <array>
#include <deque>
#include <numeric>

namespace sketchbone::selection {

namespace {

// Fronts: 0 = first loop, non-negative side; 1 = first loop, negative side; 2, 3 = last loop.
constexpr int kFronts = 4;

class Floods {
 public:
  Floods(const Mesh& mesh, const std::vector<char>& barrier)
      : mesh_(mesh), barrier_(barrier), label_(mesh.n_vertices(), -1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  int root(int f) {
    while (parent_[f] != f) f = parent_[f] = parent_[parent_[f]];
    return f;
  }
  bool same(int a, int b) { return root(a) == root(b); }
  void seed(int front, VertexHandle v) {
    const int l = label_[v.idx()];
    if (l >= 0) {
      unite(l, front);
      return;
    }
    label_[v.idx()] = front;
    queue_[front].push_back(v);
    ++count_[front];
  }
  // True when no front of f's part has anything left to grow.
  bool complete(int f) {
    for (int g = 0; g < kFronts; ++g)
      if (same(f, g) && !queue_[g].empty()) return false;
    return true;
  }
  std::size_t count(int f) {
    std::size_t n = 0;
    for (int g = 0; g < kFronts; ++g)
      if (same(f, g)) n += count_[g];
    return n;
  }
  // One vertex of each unfinished front, in turn. @return false when nothing is left.
  bool grow_round() {
    bool any = false;
    for (int f = 0; f < kFronts; ++f) {
      if (queue_[f].empty()) continue;
      any = true;
      const VertexHandle v = queue_[f].front();
      queue_[f].pop_front();
      for (auto h : mesh_.voh_range(v)) {
        if (barrier_[mesh_.edge_handle(h).idx()]) continue;
        const VertexHandle w = mesh_.to_vertex_handle(h);
        const int l = label_[w.idx()];
        if (l < 0) {
          label_[w.idx()] = f;
          queue_[f].push_back(w);
          ++count_[f];
        } else if (!same(l, f)) {
          unite(l, f);
        }
      }
    }
    return any;
  }
  int label(VertexHandle v) const { return label_[v.idx()]; }

 private:
  void unite(int a, int b) { parent_[root(a)] = root(b); }

  const Mesh& mesh_;
  const std::vector<char>& barrier_;
  std::vector<int> label_;
  std::array<int, kFronts> parent_{};
  std::array<std::deque<VertexHandle>, kFronts> queue_;
  std::array<std::size_t, kFronts> count_{};
};

Error not_separated() {
  return make_error("region_not_separated",
                    "the end cuts do not cut the limb off the rest of the mesh: draw each end "
                    "stroke straight across the limb, where it is a tube; if the limb joins the "
                    "rest of the mesh again between them (a trunk or a tail fused to the body), "
                    "no two cuts free it: select the part before the join");
}

}  // namespace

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
  Floods floods(mesh, barrier);
  for (auto h : a.crossed) {
    floods.seed(0, mesh.from_vertex_handle(h));
    floods.seed(1, mesh.to_vertex_handle(h));
  }
  for (auto h : b.crossed) {
    floods.seed(2, mesh.from_vertex_handle(h));
    floods.seed(3, mesh.to_vertex_handle(h));
  }
  // The middle is the part that holds one side of each loop.
  int middle = -1;
  while (true) {
    if (floods.same(0, 1) || floods.same(2, 3)) return not_separated();
    if (middle < 0) {
      for (int fa : {0, 1})
        for (int fb : {2, 3})
          if (floods.same(fa, fb) && floods.complete(fa)) middle = fa;
    }
    if (middle >= 0) {
      // Done once the smaller part beyond is complete too (or everything is).
      const int out_a = floods.same(middle, 0) ? 1 : 0;
      const int out_b = floods.same(middle, 2) ? 3 : 2;
      if (floods.complete(out_a) || floods.complete(out_b)) break;
    }
    if (!floods.grow_round()) break;
  }
  if (middle < 0) {
    // Every part is complete and none borders both loops.
    return make_error("overlapping_ends",
                      "no part of the surface lies between the two end cuts (they overlap or "
                      "enclose each other): draw the strokes apart, across one limb");
  }
  const int out_a = floods.same(middle, 0) ? 1 : 0;
  const int out_b = floods.same(middle, 2) ? 3 : 2;
  Region r;
  r.vertex_in.assign(mesh.n_vertices(), 0);
  for (auto v : mesh.vertices()) {
    const int l = floods.label(v);
    if (l >= 0 && floods.same(l, middle)) {
      r.vertex_in[v.idx()] = 1;
      r.vertices.push_back(v.idx());
    }
  }
  r.face_in.assign(mesh.n_faces(), 0);
  for (int vi : r.vertices)
    for (auto f : mesh.vf_range(VertexHandle(vi))) r.face_in[f.idx()] = 1;
  r.beyond_first = floods.same(out_a, out_b) ? 0 : floods.count(out_a);
  r.beyond_last = floods.same(out_a, out_b) ? 0 : floods.count(out_b);
  // The side still growing is the larger; if both finished, compare their sizes.
  const bool a_done = floods.complete(out_a), b_done = floods.complete(out_b);
  r.first_side_larger = a_done == b_done ? r.beyond_first >= r.beyond_last : b_done;
  return r;
}

}  // namespace sketchbone::selection
