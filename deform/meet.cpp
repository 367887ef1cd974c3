#include "deform/meet.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "core/geometry.h"

namespace sketchbone::deform {

using Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The most of the way to the nearest face a vertex goes in a try.
constexpr double kFreeWay = 0.45;
// Radii over which the scale of the moves grows back from a vertex held short to 1.
constexpr double kScaleRise = 0.25;

// The faces near some points, each in the cells its box meets: a query visits the faces
// whose boxes come within its distance, once each.
class FaceGrid {
 public:
  // (of the faces `among`, all when null, that come within `margin` of the points `around`;
  // cells `cell` wide, or wider where the faces are large)
  FaceGrid(const MeshGraph& g, const std::vector<Vector3d>& p, const std::vector<int>& around,
           double cell, double margin, const std::vector<int>* among = nullptr) {
    Eigen::AlignedBox3d zone;
    for (int v : around) zone.extend(p[v]);
    if (zone.isEmpty()) return;
    zone.min().array() -= margin;
    zone.max().array() += margin;
    double largest = 0;
    for (std::size_t i = 0; i < (among ? among->size() : g.corners.size()); ++i) {
      const int f = among ? (*among)[i] : static_cast<int>(i);
      Eigen::AlignedBox3d box;
      for (int v : g.corners[f]) box.extend(p[v]);
      if (!box.intersects(zone)) continue;
      faces_.push_back(f);
      boxes_.push_back(box);
      largest = std::max(largest, box.sizes().maxCoeff());
    }
    cell_ = std::max(cell, 0.5 * largest);  // (a face meets at most 3 cells along an axis)
    if (!(cell_ > 0) || !std::isfinite(cell_)) return;
    for (std::size_t i = 0; i < faces_.size(); ++i) {
      const auto lo = cell_of(boxes_[i].min()), hi = cell_of(boxes_[i].max());
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
            cells_[key({x, y, z})].push_back(static_cast<int>(i));
    }
    seen_.assign(faces_.size(), 0);
  }

  // Every face whose box comes within `distance` of q, once.
  template <class Visit>
  void visit(const Vector3d& q, double distance, const Visit& visit_face) const {
    if (cells_.empty()) return;
    const Vector3d span = Vector3d::Constant(distance);
    const auto lo = cell_of(q - span), hi = cell_of(q + span);
    ++serial_;
    if (hi[0] - lo[0] > 64 || hi[1] - lo[1] > 64 || hi[2] - lo[2] > 64) {  // (far: every face)
      for (std::size_t i = 0; i < faces_.size(); ++i)
        if (boxes_[i].exteriorDistance(q) <= distance) visit_face(faces_[i]);
      return;
    }
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto it = cells_.find(key({x, y, z}));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            if (seen_[i] == serial_) continue;
            seen_[i] = serial_;
            if (boxes_[i].exteriorDistance(q) <= distance) visit_face(faces_[i]);
          }
        }
  }

 private:
  // (clamped: a cell index stays far inside int64's range, whatever the point)
  std::array<std::int64_t, 3> cell_of(const Vector3d& p) const {
    auto index = [&](double x) {
      const double c = std::floor(x / cell_);
      return static_cast<std::int64_t>(std::isfinite(c) ? std::clamp(c, -1e6, 1e6) : 0.0);
    };
    return {index(p.x()), index(p.y()), index(p.z())};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    auto part = [](std::int64_t x) { return static_cast<std::uint64_t>(x + (1 << 20)) & 0x1fffff; };
    return part(c[0]) | part(c[1]) << 21 | part(c[2]) << 42;
  }
  double cell_ = 0;
  std::vector<int> faces_;
  std::vector<Eigen::AlignedBox3d> boxes_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
  mutable std::vector<int> seen_;
  mutable int serial_ = 0;
};

// The nearest point of another side to a vertex: of the faces that face it, beyond two edges
// of it, within `reach`.
struct Hit {
  int face = -1;
  Vector3d point = Vector3d::Zero();
  Vector3d normal = Vector3d::Zero();  // the face's (its area twice over)
  double distance = kInf;
};

class Nearest {
 public:
  explicit Nearest(const MeshGraph& g) : g_(g), mark_(g.neighbour_start.size(), -1) {}

  // (`facing`: only faces that face it; otherwise any)
  Hit operator()(int v, const std::vector<Vector3d>& p, const FaceGrid& grid, double reach,
                 bool facing = true) {
    mark_ring(v);  // its neighbourhood: two edges around it
    const int serial = serial_;
    const Vector3d normal = vertex_normal(v, p);
    Hit hit;
    const Vector3d& x = p[v];
    auto look = [&](int f) {
      const auto& c = g_.corners[f];
      if (mark_[c[0]] == serial || mark_[c[1]] == serial || mark_[c[2]] == serial) return;
      const Vector3d n = face_normal(f, p);
      if (facing && n.dot(normal) >= 0) return;  // its own sheet, or one turned away from it
      const Vector3d q = closest_on_triangle(x, p[c[0]], p[c[1]], p[c[2]]);
      const double d = (q - x).norm();
      if (d > reach || d >= hit.distance) return;
      hit = {f, q, n, d};
    };
    // Nearest first: within an eighth of the reach, then twice as far until one is found.
    for (double within = reach / 8;; within *= 2) {
      grid.visit(x, std::min(within, reach), look);
      if (hit.distance <= within || within >= reach) break;
    }
    return hit;
  }

  // Vertex v's normal at p: its faces' (each its area twice over), summed.
  Vector3d vertex_normal(int v, const std::vector<Vector3d>& p) const {
    Vector3d normal = Vector3d::Zero();
    for (int k = g_.face_start[v]; k < g_.face_start[v + 1]; ++k) normal += face_normal(g_.faces[k], p);
    return normal;
  }

 private:
  // Marks v's neighbourhood, two edges around it, with a new serial.
  void mark_ring(int v) {
    const int serial = ++serial_;
    ring_.assign(1, v);
    mark_[v] = serial;
    for (int step = 0; step < 2; ++step) {
      const std::size_t n = ring_.size();
      for (std::size_t i = 0; i < n; ++i)
        for (int k = g_.neighbour_start[ring_[i]]; k < g_.neighbour_start[ring_[i] + 1]; ++k) {
          const int w = g_.neighbours[k];
          if (mark_[w] == serial) continue;
          mark_[w] = serial;
          ring_.push_back(w);
        }
    }
  }

  Vector3d face_normal(int f, const std::vector<Vector3d>& p) const {
    const auto& c = g_.corners[f];
    return (p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]);
  }
  const MeshGraph& g_;
  std::vector<int> mark_, ring_;
  int serial_ = -1;
};

double median(std::vector<double> values) {
  std::erase_if(values, [](double d) { return !std::isfinite(d); });
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

std::vector<int> went_into_another_part(const MeshGraph& graph, const std::vector<int>& candidates,
                                        const std::vector<Vector3d>& positions, double radius,
                                        double reach) {
  std::vector<int> out;
  const double r = reach * radius;
  if (candidates.empty() || !(r > 0)) return out;
  const FaceGrid grid(graph, positions, candidates, 0.1 * radius, r);
  Nearest nearest(graph);
  for (int v : candidates) {
    const Hit hit = nearest(v, positions, grid, r);
    if (hit.face >= 0 && (positions[v] - hit.point).dot(hit.normal) < 0) out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

MeetReport meet(const MeshGraph& graph, const std::vector<char>& movable,
                const std::vector<int>& went_in, double radius, const MeetOptions& options,
                const MeetJudge& judge, std::vector<Vector3d>& positions) {
  MeetReport report;
  const std::size_t n = positions.size();
  const double reach = options.reach * radius, gap = options.gap * radius;
  const double spread = options.spread * radius;
  std::vector<int> sides;  // the vertices that went in, that may move (once each)
  for (int v : went_in)
    if (movable[v]) sides.push_back(v);
  std::sort(sides.begin(), sides.end());
  sides.erase(std::unique(sides.begin(), sides.end()), sides.end());
  report.vertices = static_cast<int>(sides.size());
  if (sides.empty() || !(reach > 0) || !(spread > 0)) return report;
  std::vector<char> on_side(n, 0), held(n, 0);  // held: what the judge refused stays
  for (int v : sides) on_side[v] = 1;
  // The faces any round can meet: near the sides' vertices, by more than they and the skin
  // around them can move.
  std::vector<int> zone;
  {
    Eigen::AlignedBox3d box;
    for (int v : sides) box.extend(positions[v]);
    box.min().array() -= 2 * (reach + spread);
    box.max().array() += 2 * (reach + spread);
    for (std::size_t f = 0; f < graph.corners.size(); ++f) {
      Eigen::AlignedBox3d face;
      for (int v : graph.corners[f]) face.extend(positions[v]);
      if (face.intersects(box)) zone.push_back(static_cast<int>(f));
    }
  }
  Nearest nearest(graph);
  auto gaps = [&](const std::vector<Vector3d>& p, std::vector<Hit>& hits) {
    const FaceGrid grid(graph, p, sides, 0.2 * radius, reach, &zone);
    hits.clear();
    for (int v : sides) hits.push_back(nearest(v, p, grid, reach));
  };
  auto median_gap = [&](const std::vector<Hit>& hits) {
    std::vector<double> d;
    for (const Hit& h : hits) d.push_back(h.distance / radius);
    return median(std::move(d));
  };
  std::vector<Hit> hits;
  gaps(positions, hits);
  report.gap_before = median_gap(hits);
  const std::vector<Vector3d> start = positions;
  std::vector<Vector3d> step(n, Vector3d::Zero());  // per vertex: the try's move
  std::vector<double> distance(n, kInf);            // along the mesh to the nearest source
  std::vector<double> scale(n, 1);                  // of a vertex's move, held short
  std::vector<int> source(n, -1), reached;
  using Entry = std::pair<double, int>;
  bool last_kept = true;
  for (int round = 0; round < options.rounds; ++round) {
    if (round > 0) gaps(positions, hits);
    // What the judge refused stays held until a round is kept; two rounds refused in a row
    // end the meeting.
    if (last_kept) std::fill(held.begin(), held.end(), 0);
    std::vector<Vector3d> normals;
    for (int v : sides) normals.push_back(nearest.vertex_normal(v, positions).normalized());
    // Each side's vertex: toward its nearest point of the other side, to `gap` from it (half
    // the way where that face's corners go the other way too).
    std::vector<Vector3d> wanted(sides.size(), Vector3d::Zero());
    bool any = false;
    for (std::size_t i = 0; i < sides.size(); ++i) {
      const Hit& h = hits[i];
      if (h.face < 0 || h.distance <= 1.05 * gap) continue;
      // (out of its own skin: a face beside it, not across, is no other side)
      if ((h.point - positions[sides[i]]).dot(normals[i]) < 0.5 * h.distance) continue;
      bool both = false;
      for (int c : graph.corners[h.face]) both |= on_side[c] != 0;
      const double share = options.step * (both ? 0.5 : 1.0);
      wanted[i] = share * (h.distance - gap) / h.distance * (h.point - positions[sides[i]]);
      any = true;
    }
    if (!any) break;
    bool kept = false;
    for (int attempt = 0; attempt < options.tries; ++attempt) {
      // The sources: the sides' vertices with their moves. Every other movable vertex
      // within `spread` of one along the mesh takes its nearest source's move, faded by the
      // distance, then smoothed.
      for (int v : reached) {
        distance[v] = kInf;
        source[v] = -1;
        step[v].setZero();
      }
      reached.clear();
      std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
      for (std::size_t i = 0; i < sides.size(); ++i) {
        const int v = sides[i];
        distance[v] = 0;
        source[v] = v;
        step[v] = wanted[i];
        reached.push_back(v);
        queue.emplace(0.0, v);
      }
      while (!queue.empty()) {
        const auto [d, u] = queue.top();
        queue.pop();
        if (d > distance[u]) continue;
        for (int k = graph.neighbour_start[u]; k < graph.neighbour_start[u + 1]; ++k) {
          const int w = graph.neighbours[k];
          if (!movable[w]) continue;
          const double dw = d + (positions[w] - positions[u]).norm();
          if (dw >= spread || dw >= distance[w]) continue;
          if (distance[w] == kInf) reached.push_back(w);
          distance[w] = dw;
          source[w] = source[u];
          queue.emplace(dw, w);
        }
      }
      for (int v : reached)
        if (distance[v] > 0) {
          const double t = distance[v] / spread, fade = (1 - t * t) * (1 - t * t);
          step[v] = fade * step[source[v]];
        }
      // Smoothed, the sides' vertices with the rest.
      const std::vector<int>& moving = reached;
      std::vector<Vector3d> next(moving.size());
      for (int sweep = 0; sweep < 4; ++sweep) {
        for (std::size_t i = 0; i < moving.size(); ++i) {
          const int v = moving[i];
          Vector3d sum = Vector3d::Zero();
          int count = 0;
          for (int k = graph.neighbour_start[v]; k < graph.neighbour_start[v + 1]; ++k) {
            const int w = graph.neighbours[k];
            sum += distance[w] < kInf ? step[w] : Vector3d::Zero();
            ++count;
          }
          next[i] = count ? Vector3d(0.5 * step[v] + 0.5 * sum / count) : step[v];
        }
        for (std::size_t i = 0; i < moving.size(); ++i) step[moving[i]] = next[i];
      }
      // No vertex goes as far as the nearest face beyond two edges of it, whichever way that
      // faces: so none passes through a face, even one that moves toward it by as much (a
      // neighbour of a side's vertex can be nearer the other side than it, and at the bottom
      // of a crease the skin folded lies beside it). The scale that takes is let grow back
      // to 1 no faster than over `kScaleRise` radii, so the skin around a vertex held short
      // does not fold against it.
      {
        const FaceGrid grid(graph, positions, sides, 0.2 * radius, reach + spread, &zone);
        for (int v : moving) {
          scale[v] = held[v] ? 0.0 : 1.0;
          const double length = step[v].norm();
          if (!(length > 0)) continue;
          const Hit h = nearest(v, positions, grid, 2 * length, false);
          scale[v] = std::min(scale[v], kFreeWay * h.distance / length);
        }
        // (least first, as Dijkstra's order: each vertex's scale is at most its neighbour's
        // and the rise along their edge)
        std::priority_queue<Entry, std::vector<Entry>, std::greater<>> lowest;
        for (int v : moving)
          if (scale[v] < 1) lowest.emplace(scale[v], v);
        while (!lowest.empty()) {
          const auto [least, v] = lowest.top();
          lowest.pop();
          if (least > scale[v]) continue;
          for (int k = graph.neighbour_start[v]; k < graph.neighbour_start[v + 1]; ++k) {
            const int w = graph.neighbours[k];
            if (distance[w] == kInf) continue;  // (not reached: it does not move)
            const double rise = (positions[v] - positions[w]).norm() / (kScaleRise * radius);
            if (least + rise < scale[w]) {
              scale[w] = least + rise;
              lowest.emplace(scale[w], w);
            }
          }
        }
        for (int v : moving) step[v] *= scale[v];
      }
      std::vector<Vector3d> tried = positions;
      for (int v : reached) tried[v] += step[v];
      if (tried == positions) break;  // all held still
      MeetVerdict verdict = judge(tried);
      if (verdict.accepted) {
        positions = std::move(tried);
        ++report.rounds;
        kept = true;
        break;
      }
      ++report.refused;
      // (what it names stays in the next try, and the skin around it grows back to its own
      // moves)
      bool more = false;
      for (int v : verdict.hold)
        if (v >= 0 && static_cast<std::size_t>(v) < n && !held[v]) {
          held[v] = 1;
          more = true;
        }
      if (!more) break;  // nothing more to hold: the round cannot be made acceptable
    }
    if (!kept && !last_kept) break;
    last_kept = kept;
  }
  gaps(positions, hits);
  report.gap_after = median_gap(hits);
  for (std::size_t v = 0; v < n; ++v) report.moved += positions[v] != start[v];
  return report;
}

}  // namespace sketchbone::deform
