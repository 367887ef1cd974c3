#include "selection/geodesic.h"

#include <algorithm>
#include <limits>
#include <queue>
#include <unordered_map>
#include <unordered_set>

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

// One pass: Dijkstra over the nodes of the active faces.
struct Graph {
  std::vector<Vector3d> pos;
  std::vector<std::vector<int>> node_faces;  // local face ids per node
  std::vector<std::vector<int>> face_nodes;  // nodes per local face
  std::vector<FaceHandle> faces;             // local face id -> face
  std::unordered_map<int, int> local_face;   // face -> local face id
};

Graph build_graph(const Mesh& mesh, const std::vector<FaceHandle>& active, int steiner) {
  Graph g;
  g.faces = active;
  g.face_nodes.resize(active.size());
  // Flat maps over the whole mesh: a memset is cheaper than hashing every corner.
  std::vector<int> vertex_node(mesh.n_vertices(), -1);
  std::vector<int> edge_first(mesh.n_edges(), -1);  // edge -> its first Steiner node
  auto new_node = [&](const Vector3d& p) {
    g.pos.push_back(p);
    g.node_faces.emplace_back();
    return static_cast<int>(g.pos.size()) - 1;
  };
  for (std::size_t fi = 0; fi < active.size(); ++fi) {
    g.local_face.emplace(active[fi].idx(), static_cast<int>(fi));
    for (auto h : mesh.fh_range(active[fi])) {
      const VertexHandle v = mesh.to_vertex_handle(h);
      int& vn = vertex_node[v.idx()];
      if (vn < 0) vn = new_node(position(mesh, v));
      g.face_nodes[fi].push_back(vn);
      g.node_faces[vn].push_back(static_cast<int>(fi));
      const EdgeHandle e = mesh.edge_handle(h);
      int& first = edge_first[e.idx()];
      if (first < 0) {
        const HalfedgeHandle h0 = mesh.halfedge_handle(e, 0);
        const Vector3d a = position(mesh, mesh.from_vertex_handle(h0));
        const Vector3d b = position(mesh, mesh.to_vertex_handle(h0));
        first = static_cast<int>(g.pos.size());
        for (int k = 1; k <= steiner; ++k)
          new_node(a + (b - a) * (static_cast<double>(k) / (steiner + 1)));
      }
      for (int k = 0; k < steiner; ++k) {
        g.face_nodes[fi].push_back(first + k);
        g.node_faces[first + k].push_back(static_cast<int>(fi));
      }
    }
  }
  return g;
}

// Adds path ends as nodes of their (active) faces; -1 for an end outside the graph.
std::vector<int> add_ends(Graph& g, const std::vector<PathEnd>& ends) {
  std::vector<int> nodes;
  for (const auto& end : ends) {
    int node = -1;
    for (FaceHandle f : {end.face, end.other_face}) {
      if (!f.is_valid()) continue;
      auto it = g.local_face.find(f.idx());
      if (it == g.local_face.end()) continue;
      if (node < 0) {
        g.pos.push_back(end.point);
        g.node_faces.emplace_back();
        node = static_cast<int>(g.pos.size()) - 1;
      }
      g.face_nodes[it->second].push_back(node);
      g.node_faces[node].push_back(it->second);
    }
    nodes.push_back(node);
  }
  return nodes;
}

struct PassResult {
  std::vector<int> nodes;  // path, source to target
  double length = std::numeric_limits<double>::infinity();
  int source = -1, target = -1;
};

PassResult dijkstra(const Graph& g, const std::vector<int>& sources,
                    const std::vector<int>& targets) {
  const std::size_t n = g.pos.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<int> target_of(n, -1), source_of(n, -1);
  for (std::size_t i = 0; i < targets.size(); ++i)
    if (targets[i] >= 0) target_of[targets[i]] = static_cast<int>(i);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i] < 0) continue;
    dist[sources[i]] = 0;
    source_of[sources[i]] = static_cast<int>(i);
    queue.emplace(0.0, sources[i]);
  }
  PassResult r;
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    if (target_of[u] >= 0) {
      r.length = d;
      r.target = target_of[u];
      for (int x = u; x >= 0; x = parent[x]) r.nodes.push_back(x);
      std::reverse(r.nodes.begin(), r.nodes.end());
      r.source = source_of[r.nodes.front()];
      return r;
    }
    for (int f : g.node_faces[u]) {
      for (int w : g.face_nodes[f]) {
        if (w == u) continue;
        const double nd = d + (g.pos[w] - g.pos[u]).norm();
        if (nd < dist[w]) {
          dist[w] = nd;
          parent[w] = u;
          queue.emplace(nd, w);
        }
      }
    }
  }
  return r;
}

int common_face(const Graph& g, int a, int b) {
  for (int fa : g.node_faces[a])
    for (int fb : g.node_faces[b])
      if (fa == fb) return fa;
  return g.node_faces[a].empty() ? -1 : g.node_faces[a].front();
}

}  // namespace

std::vector<PathEnd> cut_path_ends(const Mesh& mesh, const Cut& cut) {
  std::vector<PathEnd> ends;
  for (std::size_t i = 0; i < cut.polygon.size(); ++i) {
    const HalfedgeHandle h = cut.crossed[i];
    ends.push_back(
        {cut.polygon[i], mesh.face_handle(h), mesh.face_handle(mesh.opposite_halfedge_handle(h))});
  }
  return ends;
}

Result<SurfacePath> shortest_path(const Mesh& mesh, const std::vector<PathEnd>& sources,
                                  const std::vector<PathEnd>& targets,
                                  const std::vector<char>* face_mask,
                                  const GeodesicOptions& options) {
  auto allowed = [&](FaceHandle f) {
    return f.is_valid() && (!face_mask || (*face_mask)[f.idx()]);
  };
  std::vector<FaceHandle> active;
  for (auto f : mesh.faces())
    if (allowed(f)) active.push_back(f);

  SurfacePath best;
  std::vector<int> steiner_per_pass{options.initial_steiner};
  for (int m : options.refined_steiner) steiner_per_pass.push_back(m);
  for (std::size_t pass = 0; pass < steiner_per_pass.size(); ++pass) {
    Graph g = build_graph(mesh, active, steiner_per_pass[pass]);
    const std::vector<int> src_nodes = add_ends(g, sources);
    const std::vector<int> dst_nodes = add_ends(g, targets);
    PassResult r = dijkstra(g, src_nodes, dst_nodes);
    if (r.nodes.empty()) {
      if (pass == 0) return make_error("no_path", "no path on the surface joins the two ends");
      break;  // keep the previous pass's path
    }
    best = SurfacePath{};
    best.length = r.length;
    best.source = r.source;
    best.target = r.target;
    best.passes = static_cast<int>(pass) + 1;
    best.graph_nodes = g.pos.size();
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
      best.points.push_back(g.pos[r.nodes[i]]);
      if (i + 1 < r.nodes.size()) {
        const int f = common_face(g, r.nodes[i], r.nodes[i + 1]);
        best.faces.push_back(f >= 0 ? g.faces[f] : FaceHandle());
      }
    }
    if (pass + 1 == steiner_per_pass.size()) break;
    // Selective refinement: the next pass works in a band of faces around this path.
    std::unordered_set<int> band;
    std::vector<FaceHandle> frontier;
    for (auto f : best.faces)
      if (f.is_valid() && band.insert(f.idx()).second) frontier.push_back(f);
    for (int ring = 0; ring < options.band_rings; ++ring) {
      std::vector<FaceHandle> next;
      for (auto f : frontier)
        for (auto nb : mesh.ff_range(f))
          if (allowed(nb) && band.insert(nb.idx()).second) next.push_back(nb);
      frontier.swap(next);
    }
    // Close the band over vertex neighbours: a path through a vertex may continue through
    // any face around it.
    for (const auto& f_idx : std::vector<int>(band.begin(), band.end())) {
      for (auto v : mesh.fv_range(FaceHandle(f_idx)))
        for (auto nb : mesh.vf_range(v))
          if (allowed(nb)) band.insert(nb.idx());
    }
    active.clear();
    for (int f : band) active.push_back(FaceHandle(f));
    std::sort(active.begin(), active.end(),
              [](FaceHandle x, FaceHandle y) { return x.idx() < y.idx(); });
  }
  return best;
}

}  // namespace sketchbone::selection
