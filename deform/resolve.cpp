#include "deform/resolve.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>

#include "core/geometry.h"
#include "core/numeric.h"
#include "core/stage_clock.h"
#include "deform/dual_quat.h"
#include "deform/intersections.h"
#include "deform/meet.h"
#include "deform/silhouette.h"

namespace sketchbone::deform {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// The crease's ways (rigid or skinned parts, with or without the press off the rest), and
// the tighter softnesses the way kept is tried with.
constexpr int kCreaseWays = 4;
// The depth, in the tip ring's radii, from which a vertex of the rest inside the part
// beyond the tip counts for the pose stage.
constexpr double kTipDepth = 0.5;
constexpr std::array<double, 2> kTighter{1.0 / 3, 1.0 / 6};  // of crease_softness
// The ways the pose stage is tried again where a resolve leaves pairs: with the deform's
// own twist weight (FitOptions), then with the cylinders kept clearer (multiples of the
// ring radius). The pose the fit frees of the cylinders changes sharply with either (the
// fit settles in another pose), and the cylinders are the limb's outline, not its skin.
struct PoseTry {
  double clearance;  // 0: the caller's
  bool deform_twist;
};
constexpr std::array<PoseTry, 4> kPoseTries{{{0, true}, {1.2, false}, {1.6, false}, {2.0, false}}};

// The clearance stage 1's contacts keep (ring radii).
double pose_clearance(const ResolveOptions& options) {
  return options.pose_clearance > 0 ? options.pose_clearance : options.clearance;
}

Pose blend(const Pose& from, const Pose& to, double t) {
  Pose p;
  for (std::size_t b = 0; b < from.rotations.size(); ++b)
    p.rotations.push_back(from.rotations[b].slerp(t, to.rotations[b]).normalized());
  return p;
}

// A face whose signed area along a wanted normal must be at least `least`.
struct AreaConstraint {
  std::array<int, 3> corner;
  Vector3d want;  // unit
  double least;
};

// The faces' constraints projected, as position-based dynamics solves them: each face short
// of `accept` times its least area moves its free corners (`is_free(v)`) the least that
// gives it that area (the constraint linearised), each moved corner then given to
// `after(v, x)`; face after face, sweep after sweep. @return whether none is left short
template <class IsFree, class After>
bool project_areas(const std::vector<AreaConstraint>& faces, int sweeps, double accept,
                   const IsFree& is_free, const After& after, std::vector<Vector3d>& p) {
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool short_of_it = false;
    for (const AreaConstraint& face : faces) {
      const auto& c = face.corner;
      const Vector3d &a = p[c[0]], &b = p[c[1]], &d = p[c[2]];
      const double area = (b - a).cross(d - a).dot(face.want);
      if (area >= accept * face.least) continue;
      short_of_it = true;
      // The area's gradient at each corner.
      const std::array<Vector3d, 3> grad{(b - d).cross(face.want), (d - a).cross(face.want),
                                         face.want.cross(b - a)};
      double norm2 = 0;
      for (int j = 0; j < 3; ++j)
        if (is_free(c[j])) norm2 += grad[j].squaredNorm();
      if (!(norm2 > 0)) continue;
      const double lambda = (face.least - area) / norm2;
      for (int j = 0; j < 3; ++j) {
        if (!is_free(c[j])) continue;
        p[c[j]] += lambda * grad[j];
        after(c[j], p[c[j]]);
      }
    }
    if (!short_of_it) return true;
  }
  for (const AreaConstraint& face : faces) {  // (the last sweep may have made it)
    const auto& c = face.corner;
    if ((p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]).dot(face.want) < accept * face.least)
      return false;
  }
  return true;
}

// Points binned in a grid of cells `reach` wide: the distance from a point to the nearest
// of them, when within `reach` (otherwise infinity). Given `enough`, the search stops at
// the first point nearer than that and returns a distance under `enough` (its own, or
// the largest double below `enough` where that rounds up), not the nearest one's: for
// callers that treat every distance under `enough` alike.
class NearPoints {
 public:
  NearPoints(const std::vector<Vector3d>& points, double reach) : reach_(reach) {
    for (const auto& p : points) cells_[cell(p)].push_back(p);
    // (the corners of many faces come once each: sorted by their bits, an order whatever
    // the values)
    auto bits = [](const Vector3d& p) {
      return std::array<std::uint64_t, 3>{std::bit_cast<std::uint64_t>(p.x()),
                                          std::bit_cast<std::uint64_t>(p.y()),
                                          std::bit_cast<std::uint64_t>(p.z())};
    };
    for (auto& cell : cells_) {
      auto& in = cell.second;
      std::sort(in.begin(), in.end(),
                [&](const Vector3d& a, const Vector3d& b) { return bits(a) < bits(b); });
      in.erase(std::unique(in.begin(), in.end(),
                           [&](const Vector3d& a, const Vector3d& b) { return bits(a) == bits(b); }),
               in.end());
    }
  }
  double distance(const Vector3d& p, double enough = 0) const {
    const auto c = cell(p);
    double best = reach_ * reach_;
    const double stop = enough * enough;
    bool found = false;
    // The point's own cell first: the nearest is most often there.
    static constexpr std::array<int, 3> kOrder{0, -1, 1};
    for (int dx : kOrder)
      for (int dy : kOrder)
        for (int dz : kOrder) {
          const auto it = cells_.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells_.end()) continue;
          for (const auto& q : it->second) {
            const double d = (q - p).squaredNorm();
            if (d < best) {
              best = d;
              found = true;
              if (best < stop) return std::min(std::sqrt(best), std::nextafter(enough, 0.0));
            }
          }
        }
    return found ? std::sqrt(best) : std::numeric_limits<double>::infinity();
  }

 private:
  // (clamped: a cell index stays far inside int64's range, whatever the point)
  std::array<std::int64_t, 3> cell(const Vector3d& p) const {
    auto index = [&](double x) {
      const double c = std::floor(x / reach_);
      return static_cast<std::int64_t>(std::isfinite(c) ? std::clamp(c, -1e15, 1e15) : 0.0);
    };
    return {index(p.x()), index(p.y()), index(p.z())};
  }
  double reach_;
  std::map<std::array<std::int64_t, 3>, std::vector<Vector3d>> cells_;
};

}  // namespace

struct Resolver::Impl {
  BvhDevice device;
  const Mesh& mesh;
  const skeleton::Rig& rig;
  CutCylinder rest;
  CutCylinder with_tip;  // the rest cylinder and the part beyond the tip cut (a hand, a
                         // foot) as one more segment: what the pose stage keeps clear too
  std::vector<skeleton::Influences> ring_influences;  // per ring of with_tip
  std::vector<Vector3d> rest_points;
  std::vector<std::array<int, 3>> corners;
  std::vector<int> adjacency_start, adjacency;  // vertex neighbours (CSR)
  std::vector<int> face_start, vertex_faces;    // vertex faces (CSR)
  std::vector<int> limb_segment;                // per vertex: its segment, -1 off the limb
  std::vector<double> limb_arc;                 // per vertex: its arc length on the limb
  std::vector<int> still;                       // vertices the limb does not carry (the
                                                // rest of the mesh, its band included)
  std::vector<char> entered_at_rest;            // still vertices inside the rest cylinder
  std::vector<char> entered_tip_at_rest;        // ... or deep in the part beyond its tip
  std::unique_ptr<SelfIntersections> rig_test;  // moving: the rig's faces
  std::unique_ptr<CarriedFromInput> carried;    // of its input pairs
  std::vector<int> rig_slot;                    // per vertex: its index in rig.vertices, or -1

  Impl(const BvhDevice& d, const Mesh& m, const selection::Selection& sel,
       const skeleton::Rig& r)
      : device(d), mesh(m), rig(r), rest(rest_cylinder(sel)) {
    rest_points.resize(mesh.n_vertices());
    for (auto v : mesh.vertices()) rest_points[v.idx()] = position(mesh, v);
    std::vector<Vector3d> beyond;
    if (!rig.held_beyond_tip)
      for (int v : rig.tip_vertices) beyond.push_back(rest_points[v]);
    with_tip = with_tip_segment(rest, beyond, rig.tip_plane.normal);
    for (std::size_t i = 0; i < with_tip.rings.size(); ++i)
      ring_influences.push_back(skeleton::influences_at(rig, ring_arc(static_cast<int>(i))));
    for (auto f : mesh.faces()) {
      std::array<int, 3> c{};
      int k = 0;
      for (auto v : mesh.fv_range(f)) c[k++] = v.idx();
      corners.push_back(c);
    }
    adjacency_start.assign(mesh.n_vertices() + 1, 0);
    for (auto v : mesh.vertices()) {
      adjacency_start[v.idx() + 1] = adjacency_start[v.idx()];
      for (auto n : mesh.vv_range(v)) {
        adjacency.push_back(n.idx());
        ++adjacency_start[v.idx() + 1];
      }
    }
    face_start.assign(mesh.n_vertices() + 1, 0);
    for (const auto& c : corners)
      for (int v : c) ++face_start[v + 1];
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v) face_start[v + 1] += face_start[v];
    vertex_faces.resize(face_start.back());
    {
      std::vector<int> next(face_start.begin(), face_start.end() - 1);
      for (std::size_t f = 0; f < corners.size(); ++f)
        for (int v : corners[f]) vertex_faces[next[v]++] = static_cast<int>(f);
    }
    limb_segment.assign(mesh.n_vertices(), -1);
    limb_arc.assign(mesh.n_vertices(), 0);
    const int segments = static_cast<int>(rest.bounds.size());
    // The band behind the root cut moves with the first bone, but here it is the rest of
    // the mesh where the limb joins it: tested against the limb's cylinder, never pushed
    // out of it as the limb is.
    std::vector<char> band(mesh.n_vertices(), 0);
    for (const auto& [v, w] : rig.band) band[v] = 1;
    for (std::size_t i = 0; i < rig.vertices.size(); ++i) {
      if (band[rig.vertices[i]]) continue;
      int s = 0;
      while (s + 1 < segments && rig.arc[i] > ring_arc(s + 1)) ++s;
      limb_segment[rig.vertices[i]] = std::max(0, std::min(s, segments - 1));
      limb_arc[rig.vertices[i]] = rig.arc[i];
    }
    for (std::size_t v = 0; v < limb_segment.size(); ++v)
      if (limb_segment[v] < 0) still.push_back(static_cast<int>(v));
    entered_at_rest.assign(mesh.n_vertices(), 0);
    for (const auto& p : detect(rest, rest_points, still).penetrating)
      entered_at_rest[p.vertex] = 1;
    entered_tip_at_rest.assign(mesh.n_vertices(), 0);
    for (const auto& p : detect(with_tip, rest_points, still, tip_depths(with_tip)).penetrating)
      entered_tip_at_rest[p.vertex] = 1;
    rig_test = std::make_unique<SelfIntersections>(device, mesh, rig.faces);
    carried = std::make_unique<CarriedFromInput>(mesh, rig_test->input_pairs());
    rig_slot.assign(mesh.n_vertices(), -1);
    for (std::size_t k = 0; k < rig.vertices.size(); ++k)
      rig_slot[rig.vertices[k]] = static_cast<int>(k);
  }

  // Stage 1: the fit solved again with contacts, blended back within the fit budget
  // (`pose` and `positions` updated).
  void pose_stage(const std::vector<Target>& targets, const ResolveOptions& options, Pose& pose,
                  std::vector<Vector3d>& positions, ResolveReport& report) const;
  // The posed limb's parts as each target's view sees them (silhouette.h): each bone's part
  // (the faces whose first corner it moves most) and the part beyond the tip, each with its
  // points' pixels and its region at the pose the stage starts from.
  struct SilhouetteParts {
    struct Part {
      std::vector<int> points;                  // mesh vertices
      std::vector<std::array<int, 3>> faces;    // into `points`
      std::vector<int> samples;                 // of `points`, evenly
      std::vector<std::vector<Vector2d>> at;    // per view: the points' pixels
      std::vector<Eigen::AlignedBox2d> frames;  // per view
      std::vector<ViewRegion> regions;          // per view
    };
    std::vector<const Target*> views;
    std::vector<Part> parts;
    mutable std::vector<Vector3d> skinned;  // (kept between poses: only the rig is written)
  };
  // The rig's vertices at `pose` written into `positions` (the resolver's points where it is
  // empty): by options.skin_pose where the caller skins them, else by the rig's weights.
  void skin_at(const Pose& pose, std::vector<Vector3d>& positions,
               const ResolveOptions& options) const {
    if (!options.skin_pose) return skin(rig, pose, rest_points, positions, options.skin);
    if (positions.size() != rest_points.size()) positions = rest_points;
    options.skin_pose(pose, positions);
  }

  SilhouetteParts silhouette_parts(const std::vector<Target>& targets, const Pose& pose,
                                   const ResolveOptions& options) const {
    constexpr std::size_t kSamples = 256;  // per part, of its points (evenly)
    SilhouetteParts out;
    for (const auto& t : targets) out.views.push_back(&t);
    const int bones = std::max(rig.bones(), 0);
    std::vector<int> part_of(rest_points.size(), -1);
    for (int v : rig.vertices)
      if (const int bone = heaviest_bone(v); bone >= 0 && bone < bones) part_of[v] = bone;
    for (int v : rig.tip_vertices) part_of[v] = bones;  // (a part of its own: a hand)
    std::vector<SilhouetteParts::Part> parts(static_cast<std::size_t>(bones) + 1);
    std::vector<int> local(rest_points.size(), -1), local_part(rest_points.size(), -1);
    for (int f : rig.faces) {
      const auto& c = corners[f];
      const int part = part_of[c[0]];
      if (part < 0 || part_of[c[1]] < 0 || part_of[c[2]] < 0) continue;
      auto& p = parts[part];
      std::array<int, 3> face{};
      for (int k = 0; k < 3; ++k) {
        if (local_part[c[k]] != part) {
          local_part[c[k]] = part;
          local[c[k]] = static_cast<int>(p.points.size());
          p.points.push_back(c[k]);
        }
        face[k] = local[c[k]];
      }
      p.faces.push_back(face);
    }
    skin_at(pose, out.skinned, options);
    const std::vector<Vector3d>& at = out.skinned;
    for (auto& p : parts) {
      if (p.faces.empty()) continue;
      const std::size_t stride = (p.points.size() + kSamples - 1) / kSamples;
      for (std::size_t k = 0; k < p.points.size(); k += stride) p.samples.push_back(static_cast<int>(k));
      for (const Target* view : out.views) {
        p.at.push_back(pixels(*view, p, at));
        p.frames.push_back(part_frame(p.at.back()));
        p.regions.emplace_back(p.at.back(), p.faces, p.frames.back());
      }
      out.parts.push_back(std::move(p));
    }
    return out;
  }
  // A part's points at `positions`, in a view's pixels (NaN where one is behind the eye,
  // or so near it that it lands more than 1e7 pixels out).
  static std::vector<Vector2d> pixels(const Target& view, const SilhouetteParts::Part& part,
                                      const std::vector<Vector3d>& positions) {
    constexpr double kFarthest = 1e7;
    std::vector<Vector2d> px;
    px.reserve(part.points.size());
    for (int v : part.points) {
      const auto p = project_to_pixel(view.camera, positions[v]);
      px.push_back(p && p->cwiseAbs().maxCoeff() <= kFarthest
                       ? *p
                       : Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    return px;
  }
  // How far a part's silhouette moved from where `parts` has it, at `positions` (every
  // vertex): in pixels, the most of any part in any view (silhouette_moved; past `enough`,
  // no more is measured).
  double silhouette_moved_at(const SilhouetteParts& parts, const std::vector<Vector3d>& positions,
                             double enough) const {
    double worst = 0;
    for (const auto& p : parts.parts)
      for (std::size_t v = 0; v < parts.views.size(); ++v) {
        const auto now = pixels(*parts.views[v], p, positions);
        const ViewRegion region(now, p.faces, p.frames[v]);
        worst = std::max(worst,
                         silhouette_moved(p.at[v], p.regions[v], now, region, p.samples, enough));
        if (enough > 0 && worst > enough) return worst;
      }
    return worst;
  }
  // The same at `pose`, skinned.
  double silhouette_moved_at(const SilhouetteParts& parts, const Pose& pose,
                             const ResolveOptions& options, double enough) const {
    skin_at(pose, parts.skinned, options);
    return silhouette_moved_at(parts, parts.skinned, enough);
  }

  // One resolve, its pose stage at pose_clearance(options) and options.pose_twist
  // (Resolver::resolve tries it again other ways where pairs are left).
  ResolveReport resolve_once(const std::vector<Target>& targets, Pose& pose,
                             std::vector<Vector3d>& positions, const ResolveOptions& options) const;
  // Stage 2: the surface pushed apart where pairs are left. @return the pairs left
  // Where `from` is given (the rig test's baseline at `from_at`, the rest of the mesh at
  // rest there), the pairs of the rig's faces are taken from it.
  std::size_t surface_stage(const Pose& pose, const ResolveOptions& options,
                            std::vector<Vector3d>& positions, ResolveReport& report,
                            const SelfIntersections::Baseline* from,
                            const std::vector<Vector3d>& from_at) const;

  // The edges with a corner on the limb (its band included), and the edges whose length
  // at `now` is more than twice or less than half their length at `before`: of those, and
  // of the rest of the mesh's edges that moved (the pushes move it out of the limb: a leg
  // swung across the other pushed its knee into a spike, 36 edges off the limb torn).
  std::pair<int, int> damaged_edges(const std::vector<Vector3d>& before,
                                    const std::vector<Vector3d>& now) const {
    int edges = 0, damaged = 0;
    auto torn = [&](int v, int n) {
      const double was = (before[v] - before[n]).norm(), is = (now[v] - now[n]).norm();
      return was > 0 && (is > 2 * was || is < 0.5 * was);
    };
    for (int v : rig.vertices)
      for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k) {
        const int n = adjacency[k];
        if (rig_slot[n] >= 0 && n < v) continue;  // counted from its other end
        ++edges;
        damaged += torn(v, n);
      }
    for (std::size_t i = 0; i < now.size(); ++i) {
      const int v = static_cast<int>(i);
      if (rig_slot[v] >= 0 || now[v] == before[v]) continue;
      for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k) {
        const int n = adjacency[k];
        if (rig_slot[n] >= 0) continue;                 // (counted with the limb's)
        if (n < v && now[n] != before[n]) continue;     // counted from its other end
        damaged += torn(v, n);
      }
    }
    return {edges, damaged};
  }

  // The median radius of the cuts along bone b (the mean radius where it has none).
  double bone_radius(int b) const {
    std::vector<double> radii;
    for (std::size_t i = 0; i < rest.rings.size(); ++i) {
      const double a = ring_arc(static_cast<int>(i));
      if (a >= rig.joint_arc[b] && a <= rig.joint_arc[b + 1]) radii.push_back(rest.rings[i].radius);
    }
    if (radii.empty()) return rig.radius;
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    return radii[radii.size() / 2];
  }

  // The contact plane of an inner joint bent by more than crease_bend_deg (crease_stage).
  struct ContactPlane {
    int joint = 0;
    Vector3d point, normal;  // through the joint; the normal from the parent's part to the
                             // child's
    Vector3d inside;         // the inside of the bend: between the two bones
  };
  std::vector<ContactPlane> contact_planes(const Pose& pose, const ResolveOptions& options) const {
    std::vector<ContactPlane> planes;
    const auto joints = posed_joints(rig, pose);
    for (int j = 1; j + 1 < static_cast<int>(joints.size()); ++j) {
      const Vector3d to_parent = (joints[j - 1] - joints[j]).normalized();
      const Vector3d to_child = (joints[j + 1] - joints[j]).normalized();
      const double between = std::acos(std::clamp(to_parent.dot(to_child), -1.0, 1.0));
      if (std::numbers::pi - between < options.crease_bend_deg * kDeg) continue;
      const Vector3d across = to_child - to_child.dot(to_parent) * to_parent;
      if (across.norm() < 1e-9) continue;  // turned all the way back: no plane between
      // The plane's line in the bones' plane makes the angle phi with the parent bone:
      // distance to the parent's axis over its radius equals the child's over its.
      const double ra = bone_radius(j - 1), rb = bone_radius(j);
      const double phi = std::atan2(ra * std::sin(between), rb + ra * std::cos(between));
      planes.push_back({j, joints[j], -std::sin(phi) * to_parent + std::cos(phi) * across.normalized(),
                        (to_parent + to_child).normalized()});
    }
    return planes;
  }

  // At each inner joint bent by more than crease_bend_deg, the two bones' parts of the limb
  // meet at their contact plane: the plane through the joint where a point is as deep in
  // one part as in the other, by its depth over the part's radius (for parts of one radius,
  // the plane that bisects the bend). Each part's skin on the inside of the bend is pressed
  // against it from its own side: its distance u past the plane goes through a smooth
  // monotone map that is the identity from `crease_softness` radii before the plane and
  // tends to a hair (half a percent of the radius) before it, however deep the skin went.
  // The map keeps the order of the skin along the plane's normal, so a part's skin pressed
  // this way does not pass through itself, and the two parts stay on their sides of a gap
  // of 1% of the radius where they went deepest: the contact of implicit skinning, with
  // the cut cylinders as the parts' fields (so where the blend below is whole; at its
  // edges it fades, and the exact test judges the result). The skin pressed is the skinned
  // one (kSkinned), or each part's rest skin carried rigidly by its bone (kRigid: the
  // blend of the bones folds the inside of a sharp bend over itself, a rigid part does
  // not; there the whole inside of the bend is carried rigidly, pressed or not). Only on
  // the inside of the bend (on the outside the plane runs through skin that the bend keeps
  // apart) and near a new pair (wholly within half of crease_reach radii of a new pair's
  // corner, not at all beyond), each blended in smoothly. Then, if `off_the_rest`, the
  // limb is pressed off the rest of the mesh where it entered it (and if not `at_planes`,
  // only that). Returns the vertices moved.
  enum class CreaseParts { kSkinned, kRigid };
  int crease_stage(const Pose& pose, const ResolveOptions& options, CreaseParts parts,
                   bool at_planes, bool off_the_rest,
                   const std::vector<std::pair<int, int>>& pairs,
                   std::vector<Vector3d>& positions) const {
    std::vector<Vector3d> contact;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int v : corners[face]) contact.push_back(positions[v]);
    const double r = rig.radius, reach = options.crease_reach * r;
    if (contact.empty() || !(r > 0) || !(reach > 0)) return 0;
    const NearPoints near_contact(contact, reach);
    const double hair = 0.005 * r, soft = std::max(options.crease_softness * r, 2 * hair);
    auto smooth = [](double t) {
      t = std::clamp(t, 0.0, 1.0);
      return t * t * (3 - 2 * t);
    };
    // The map of u, the distance past the plane (negative before it).
    auto pressed = [&](double u) {
      return u <= -soft ? u : -hair - (soft - hair) * std::exp(-(u + soft) / (soft - hair));
    };
    const auto motions = bone_motions(rig, pose);
    std::vector<char> moved(positions.size(), 0);
    for (const ContactPlane& plane : at_planes ? contact_planes(pose, options)
                                               : std::vector<ContactPlane>()) {
      const int j = plane.joint;
      const Vector3d &n = plane.normal, &inside = plane.inside;
      const double lo = rig.joint_arc[j - 1], mid = rig.joint_arc[j], hi = rig.joint_arc[j + 1];
      for (std::size_t k = 0; k < rig.vertices.size(); ++k) {
        const double a = rig.arc[k];
        if (a < lo || a > hi) continue;
        const int v = rig.vertices[k];
        Vector3d& p = positions[v];
        const double w_inside = smooth(inside.dot(p - plane.point) / (0.5 * r));
        if (w_inside <= 0) continue;
        const double w = w_inside * (1 - smooth(2 * near_contact.distance(p, reach / 2) / reach - 1));
        if (w <= 0) continue;
        const bool child = a > mid;
        const double side = child ? -1 : 1;  // u = side * (signed distance to the plane)
        // (a vertex two bent joints reach: the second presses it from where the first left
        // it, rigid or not)
        const Vector3d q = parts == CreaseParts::kRigid && !moved[v]
                               ? motions[child ? j : j - 1].apply(rest_points[v])
                               : p;
        const double u = side * n.dot(q - plane.point);
        const Vector3d target = q + side * (pressed(u) - u) * n;
        if (target == p) continue;
        p += w * (target - p);
        moved[v] = 1;
      }
    }
    if (off_the_rest) press_off_the_rest(pairs, options, positions, moved);
    return static_cast<int>(std::count(moved.begin(), moved.end(), 1));
  }

  // Where the limb entered the rest of the mesh (a finger turned into its neighbour, a leg
  // into the belly), the rest stays and the limb yields: each patch of the rest's faces in
  // new pairs (faces within two limb radii of each other) is taken as its tangent plane,
  // through its farthest point toward the limb, and the limb's skin near the patch is
  // pressed against it from its side by the crease's map (the order of the skin along the
  // plane's normal kept, so it does not pass through itself).
  void press_off_the_rest(const std::vector<std::pair<int, int>>& pairs,
                          const ResolveOptions& options, std::vector<Vector3d>& positions,
                          std::vector<char>& moved) const {
    const double r = rig.radius, reach = options.crease_reach * r;
    const double hair = 0.005 * r, soft = std::max(options.crease_softness * r, 2 * hair);
    if (!(r > 0) || !(reach > 0)) return;
    std::vector<char> on_rig(positions.size(), 0);
    for (int v : rig.vertices) on_rig[v] = 1;
    std::vector<std::pair<int, int>> touching;  // (the rest's face, the limb's)
    for (const auto& [f, g] : pairs) {
      if (of_rest(f) && of_limb(g)) touching.emplace_back(f, g);
      if (of_rest(g) && of_limb(f)) touching.emplace_back(g, f);
    }
    if (touching.empty()) return;
    auto centroid = [&](int f) {
      const auto& c = corners[f];
      return Vector3d((positions[c[0]] + positions[c[1]] + positions[c[2]]) / 3);
    };
    // Patches: the rest's faces joined where within two radii (union-find).
    std::vector<int> parent(touching.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < touching.size(); ++i)
      for (std::size_t k = i + 1; k < touching.size(); ++k)
        if ((centroid(touching[i].first) - centroid(touching[k].first)).squaredNorm() < 4 * r * r)
          parent[find(static_cast<int>(i))] = find(static_cast<int>(k));
    std::map<int, std::vector<std::size_t>> patches;
    for (std::size_t i = 0; i < touching.size(); ++i) patches[find(static_cast<int>(i))].push_back(i);
    auto smooth = [](double t) {
      t = std::clamp(t, 0.0, 1.0);
      return t * t * (3 - 2 * t);
    };
    auto pressed = [&](double u) {
      return u <= -soft ? u : -hair - (soft - hair) * std::exp(-(u + soft) / (soft - hair));
    };
    for (const auto& [root, members] : patches) {
      Vector3d normal = Vector3d::Zero();
      double area = 0;
      std::vector<int> faces;
      std::vector<Vector3d> near;  // the pairs' corners
      for (std::size_t i : members) {
        const int f = touching[i].first;
        faces.push_back(f);
        const auto& c = corners[f];
        const Vector3d twice =
            (positions[c[1]] - positions[c[0]]).cross(positions[c[2]] - positions[c[0]]);
        normal += twice;
        area += twice.norm();
        for (int face : {touching[i].first, touching[i].second})
          for (int v : corners[face]) near.push_back(positions[v]);
      }
      // A patch whose faces face every way (the limb went in and out again) has no plane.
      if (!(normal.norm() > 0.2 * area)) continue;
      const NearPoints near_patch(near, reach);
      // Toward the limb, whichever way the mesh is wound: from the patch to the middle of
      // the limb's skin near it (the limb's faces in the pairs have crossed into the rest,
      // the middle of its skin around them has not).
      Vector3d patch = Vector3d::Zero(), limb = Vector3d::Zero();
      for (int f : faces) patch += centroid(f) / static_cast<double>(faces.size());
      int around = 0;
      for (int v : rig.vertices)
        if (limb_segment[v] >= 0 && near_patch.distance(positions[v], reach) < reach) {
          limb += positions[v];
          ++around;
        }
      if (around == 0) continue;
      const Vector3d towards_limb = limb / around - patch;
      const Vector3d m = normal.dot(towards_limb) >= 0 ? Vector3d(normal.normalized())
                                                       : Vector3d(-normal.normalized());
      double front = -std::numeric_limits<double>::infinity();
      for (int f : faces)
        for (int v : corners[f]) {
          front = std::max(front, m.dot(positions[v]));
          for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k)
            if (!on_rig[adjacency[k]]) front = std::max(front, m.dot(positions[adjacency[k]]));
        }
      for (int v : rig.vertices) {
        if (limb_segment[v] < 0) continue;
        Vector3d& p = positions[v];
        const double w = 1 - smooth(2 * near_patch.distance(p, reach / 2) / reach - 1);
        if (w <= 0) continue;
        const double u = front - m.dot(p);  // how far past the plane, into the rest
        if (u <= -soft) continue;
        p += w * (u - pressed(u)) * m;
        moved[v] = 1;
      }
    }
  }

  // Whether face f has a corner on the limb; none on the rig (a face of the rest of the
  // mesh, the band behind the root cut not included).
  bool of_limb(int f) const {
    for (int v : corners[f])
      if (limb_segment[v] >= 0) return true;
    return false;
  }
  bool of_rest(int f) const {
    for (int v : corners[f])
      if (rig_slot[v] >= 0) return false;
    return true;
  }

  // Which ways of pressing a crease can take a pair of `pairs`: the press against a bent
  // joint's contact plane, one of two faces of the limb both within that joint's two bones
  // (`across`); the press off the rest of the mesh, one of a face of the limb and one of
  // the rest (`with_rest`).
  std::pair<bool, bool> crease_pairs(const Pose& pose, const ResolveOptions& options,
                                     const std::vector<std::pair<int, int>>& pairs) const {
    const auto planes = contact_planes(pose, options);
    // The face's arc along the limb (the mean of its corners' on the limb), or -1 off it.
    auto arc = [&](int f) {
      double sum = 0;
      int n = 0;
      for (int v : corners[f])
        if (limb_segment[v] >= 0) {
          sum += limb_arc[v];
          ++n;
        }
      return n ? sum / n : -1.0;
    };
    bool across = false, with_rest = false;
    for (const auto& [f, g] : pairs) {
      const double a = arc(f), b = arc(g);
      with_rest |= (a >= 0 && of_rest(g)) || (b >= 0 && of_rest(f));
      if (a < 0 || b < 0) continue;
      for (const ContactPlane& plane : planes) {
        const double lo = rig.joint_arc[plane.joint - 1], hi = rig.joint_arc[plane.joint + 1];
        across |= std::min(a, b) >= lo && std::max(a, b) <= hi;
      }
    }
    return {across, with_rest};
  }

  // The bone that weighs most on vertex v (-1: the fixed mesh, or v is not the rig's).
  int heaviest_bone(int v) const {
    const int k = rig_slot[v];
    if (k < 0) return -1;
    const skeleton::Influences& inf = rig.influences[k];
    int bone = -1;
    double most = -1;
    for (int i = 0; i < inf.count; ++i)
      if (inf.weight[i] > most) {
        most = inf.weight[i];
        bone = inf.bone[i];
      }
    return bone;
  }

  // Face f's rest normal (its area twice over) turned the way the pose turns the bone
  // that weighs most on its first corner: the way the skin should face there.
  Vector3d wanted_normal(const std::vector<RigidMotion>& motions, int f) const {
    const auto& c = corners[f];
    const Vector3d rest_n =
        (rest_points[c[1]] - rest_points[c[0]]).cross(rest_points[c[2]] - rest_points[c[0]]);
    const int bone = heaviest_bone(c[0]);
    return bone < 0 ? rest_n : motions[bone].turn(rest_n);
  }

  // The rig's faces turned over at `p`, against their wanted normal (the session measures
  // a deform's the same way).
  std::vector<int> turned_faces(const std::vector<RigidMotion>& motions,
                                const std::vector<Vector3d>& p) const {
    std::vector<int> turned;
    for (int f : rig.faces) {
      const auto& c = corners[f];
      if ((p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]).dot(wanted_normal(motions, f)) < 0)
        turned.push_back(f);
    }
    return turned;
  }

  // Turned-over faces turned back. The faces with a corner on one of `turned` must face
  // their wanted way with a signed area of at least 2% of their rest area; a face short of
  // it moves those of its corners that are `turned`'s on the rig the least that makes it
  // so (the constraint linearised), face after face, sweep after sweep (a constraint
  // projection, as position-based dynamics solves them). Skin on the inside of a bent
  // joint stays on its side of the joint's contact plane (a hair before it, or where it was
  // if further on), so the contact is kept. @return the vertices it may have moved
  std::vector<int> unfold(const std::vector<RigidMotion>& motions,
                          const std::vector<ContactPlane>& planes, const std::vector<int>& turned,
                          std::vector<Vector3d>& p) const {
    constexpr int kSweeps = 50;
    constexpr double kLeastArea = 0.02;
    std::vector<int> slot(p.size(), -1);  // per vertex: its index in `members`
    std::vector<int> members;
    for (int f : turned)
      for (int v : corners[f])
        if (rig_slot[v] >= 0 && slot[v] < 0) {
          slot[v] = static_cast<int>(members.size());
          members.push_back(v);
        }
    struct Keep {
      Vector3d point, toward;  // a point of the plane, its normal toward the other part
      double bound;            // the most the vertex may be past the plane along it
    };
    std::vector<std::vector<Keep>> keep(members.size());
    const double hair = 0.005 * rig.radius;
    for (const ContactPlane& plane : planes) {
      const int j = plane.joint;
      const double lo = rig.joint_arc[j - 1], mid = rig.joint_arc[j], hi = rig.joint_arc[j + 1];
      for (std::size_t i = 0; i < members.size(); ++i) {
        const Vector3d& x = p[members[i]];
        const double a = rig.arc[rig_slot[members[i]]];
        if (a < lo || a > hi || plane.inside.dot(x - plane.point) <= 0) continue;
        const Vector3d toward = a > mid ? Vector3d(-plane.normal) : plane.normal;
        keep[i].push_back({plane.point, toward, std::max(toward.dot(x - plane.point), -hair)});
      }
    }
    std::vector<AreaConstraint> faces;
    for (int f : rig.faces) {
      const auto& c = corners[f];
      if (slot[c[0]] < 0 && slot[c[1]] < 0 && slot[c[2]] < 0) continue;
      const Vector3d want = wanted_normal(motions, f);
      faces.push_back({c, want.normalized(), kLeastArea * want.norm()});
    }
    project_areas(
        faces, kSweeps, 1.0, [&](int v) { return slot[v] >= 0; },
        [&](int v, Vector3d& x) {
          for (const Keep& k : keep[slot[v]]) {
            const double u = k.toward.dot(x - k.point);
            if (u > k.bound) x -= (u - k.bound) * k.toward;
          }
        },
        p);
    return members;
  }

  // The intersecting pairs at `p` the input lacked that hold one of `faces` (ascending, a
  // few): each face against every face of the mesh whose box meets theirs (found through
  // a grid of their boxes, cells as wide as the widest).
  std::vector<std::pair<int, int>> new_pairs_with(const std::vector<int>& faces,
                                                  const std::vector<Vector3d>& p) const {
    auto box_of = [&](int f) {
      Eigen::AlignedBox3d b;
      for (int v : corners[f]) b.extend(p[v]);
      return b;
    };
    Eigen::AlignedBox3d all;
    std::vector<Eigen::AlignedBox3d> boxes;
    double widest = 0;
    for (int f : faces) {
      boxes.push_back(box_of(f));
      all.extend(boxes.back());
      widest = std::max(widest, boxes.back().sizes().maxCoeff());
    }
    std::vector<std::pair<int, int>> found;
    if (faces.empty()) return found;
    // (cells of at least a thousandth of the span: a face without extent bins somewhere)
    const double cell = std::max(widest, 1e-3 * all.sizes().maxCoeff());
    const bool binned = cell > 0 && std::isfinite(cell);
    constexpr std::int64_t kSpan = 1 << 20;  // (cells per axis, at most)
    auto index = [&](double x, int k) {      // (clamped: a face far away is in no cell)
      const double c = std::floor((x - all.min()[k]) / cell);
      return static_cast<std::int64_t>(std::isfinite(c) ? std::clamp(c, -1.0, double(kSpan)) : -1.0);
    };
    std::unordered_map<std::int64_t, std::vector<int>> grid;  // cell -> query faces
    auto key = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      return (x * kSpan + y) * kSpan + z;
    };
    std::int64_t most = 0;
    if (binned) {
      for (int k = 0; k < 3; ++k) most = std::max(most, index(all.max()[k], k) + 1);
      for (std::size_t i = 0; i < boxes.size() && most < kSpan; ++i)
        for (std::int64_t x = index(boxes[i].min().x(), 0); x <= index(boxes[i].max().x(), 0); ++x)
          for (std::int64_t y = index(boxes[i].min().y(), 1); y <= index(boxes[i].max().y(), 1); ++y)
            for (std::int64_t z = index(boxes[i].min().z(), 2); z <= index(boxes[i].max().z(), 2); ++z)
              grid[key(x, y, z)].push_back(static_cast<int>(i));
    }
    const bool by_grid = binned && most < kSpan;
    std::vector<int> seen(faces.size(), -1);
    auto test = [&](int g, const Eigen::AlignedBox3d& bg, std::size_t i) {
      const int f = faces[i];
      if (f == g || !boxes[i].intersects(bg)) return;
      // (one of both in `faces` is tested once, from the lower)
      if (g < f && std::binary_search(faces.begin(), faces.end(), g)) return;
      if (faces_intersect(corners[f], corners[g], p)) found.emplace_back(std::min(f, g), std::max(f, g));
    };
    for (int g = 0; g < static_cast<int>(corners.size()); ++g) {
      const Eigen::AlignedBox3d bg = box_of(g);
      if (!all.intersects(bg)) continue;
      if (!by_grid) {
        for (std::size_t i = 0; i < faces.size(); ++i) test(g, bg, i);
        continue;
      }
      // (the cells of g's box within the span)
      std::array<std::int64_t, 3> lo{}, hi{};
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::max<std::int64_t>(0, index(bg.min()[k], k));
        hi[k] = std::min<std::int64_t>(most - 1, index(bg.max()[k], k));
      }
      const double cells = double(hi[0] - lo[0] + 1) * double(hi[1] - lo[1] + 1) * double(hi[2] - lo[2] + 1);
      if (cells > static_cast<double>(faces.size())) {  // (a face far larger than theirs)
        for (std::size_t i = 0; i < faces.size(); ++i) test(g, bg, i);
        continue;
      }
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
            const auto it = grid.find(key(x, y, z));
            if (it == grid.end()) continue;
            for (int i : it->second) {
              if (seen[i] == g) continue;
              seen[i] = g;
              test(g, bg, static_cast<std::size_t>(i));
            }
          }
    }
    std::sort(found.begin(), found.end());
    return new_pairs(rig_test->input_pairs(), found);
  }

  // The faces turned over at `positions` within two limb radii of the contact (their
  // corners, at `skinned`, as `near_contact` measures them) turned back by unfold(): all at
  // once where that leaves no more than `pairs` pairs and the skin whole (edges against
  // `skinned`), else each patch of them (faces sharing a corner) on its own where that
  // does, and turns fewer of the faces around it over. `pairs` is updated; the report
  // counts the faces turned back. With `uncarried`, `pairs` and what is counted against it
  // leave out the rest's own crossings carried along (CarriedFromInput). @return whether
  // `positions` changed
  bool turn_back(const Pose& pose, const ResolveOptions& options,
                 const std::vector<Vector3d>& skinned, const NearPoints& near_contact,
                 std::size_t& pairs, std::vector<Vector3d>& positions, ResolveReport& report,
                 bool uncarried = false) const {
    auto counted = [&](const std::vector<std::pair<int, int>>& found) {
      return found.size() - (uncarried ? static_cast<std::size_t>(carried_count(found)) : 0);
    };
    const auto motions = bone_motions(rig, pose);
    const auto turned = turned_faces_near(motions, near_contact, skinned, positions);
    if (turned.empty()) return false;
    const auto planes = contact_planes(pose, options);
    const int damaged_at_start = damaged_edges(skinned, positions).second;
    bool changed = false;
    auto turned_among = [&](const std::vector<int>& faces, const std::vector<Vector3d>& p) {
      int n = 0;
      for (int f : faces) {
        const auto& c = corners[f];
        n += (p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]).dot(wanted_normal(motions, f)) < 0;
      }
      return n;
    };
    auto turn = [&](const std::vector<int>& faces) {
      std::vector<Vector3d> p = positions;
      const auto members = unfold(motions, planes, faces, p);
      // Only the faces around what moved can have gained or lost a pair or turned over.
      std::vector<int> around;
      for (int v : members)
        if (p[v] != positions[v])
          for (auto f : mesh.vf_range(VertexHandle(v))) around.push_back(f.idx());
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      if (around.empty() || turned_among(around, p) >= turned_among(around, positions))
        return false;
      const auto [edges, damaged] = damaged_edges(skinned, p);
      if (damaged > std::max<double>(damaged_at_start, options.max_damaged_edges * edges))
        return false;
      const std::size_t lost = counted(new_pairs_with(around, positions));
      const std::size_t n = pairs - std::min(pairs, lost) + counted(new_pairs_with(around, p));
      if (n > pairs) return false;
      pairs = n;
      positions = std::move(p);
      changed = true;
      return true;
    };
    if (!turn(turned)) {
      // Patches: faces joined through shared corners.
      std::vector<int> parent(turned.size());
      std::iota(parent.begin(), parent.end(), 0);
      auto find = [&](int i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
      };
      std::map<int, int> face_at;  // corner -> a turned face of it
      for (std::size_t i = 0; i < turned.size(); ++i)
        for (int v : corners[turned[i]]) {
          const auto [it, fresh] = face_at.emplace(v, static_cast<int>(i));
          if (!fresh) parent[find(static_cast<int>(i))] = find(it->second);
        }
      std::map<int, std::vector<int>> patches;
      for (std::size_t i = 0; i < turned.size(); ++i)
        patches[find(static_cast<int>(i))].push_back(turned[i]);
      for (const auto& [root, faces] : patches) turn(faces);
    }
    int back = 0;
    for (int f : turned) {
      const auto& c = corners[f];
      back += (positions[c[1]] - positions[c[0]])
                  .cross(positions[c[2]] - positions[c[0]])
                  .dot(wanted_normal(motions, f)) >= 0;
    }
    report.unfolded_faces += back;
    return changed;
  }

  // The pairs of `pairs` that are pleats: two faces with every corner on the rig, at most
  // `rings` rings of
  // edges apart (the skin folded over itself where it was nearly flat, as the fade of a
  // press or a push can leave it at the side of a bent knee), not two sides of a contact.
  std::vector<std::pair<int, int>> pleats(const std::vector<std::pair<int, int>>& pairs,
                                          int rings) const {
    std::vector<std::pair<int, int>> found;
    std::vector<int> seen(mesh.n_vertices(), -1), frontier, next;
    int serial = 0;
    for (const auto& [f, g] : pairs) {
      bool on_rig = true;
      for (int face : {f, g})
        for (int v : corners[face]) on_rig &= rig_slot[v] >= 0;
      if (!on_rig) continue;
      ++serial;
      frontier.assign(corners[f].begin(), corners[f].end());
      for (int v : frontier) seen[v] = serial;
      const std::array<int, 3>& far_corners = corners[g];  // (a binding is not captured)
      auto reached = [&] {
        for (int v : far_corners)
          if (seen[v] == serial) return true;
        return false;
      };
      for (int ring = 0; ring < rings && !reached(); ++ring) {
        next.clear();
        for (int v : frontier)
          for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k)
            if (seen[adjacency[k]] != serial) {
              seen[adjacency[k]] = serial;
              next.push_back(adjacency[k]);
            }
        frontier.swap(next);
      }
      if (reached()) found.emplace_back(f, g);
    }
    return found;
  }

  // The pleats left at `positions` smoothed out: the rig's vertices within a few rings of a
  // pleat's corners each moved halfway toward the mean of its neighbours, sweep after sweep
  // (a wider region, and more sweeps, each try), what that turned over near the contact
  // turned back (turn_back), kept at the first try that leaves fewer pairs (`pairs` is
  // updated: the faces around what moved counted again), no more faces turned over near
  // the contact (`turned_near`) and the skin whole (edges against `skinned`). @return
  // whether `positions` changed
  template <class TurnedNear>
  bool smooth_pleats(const Pose& pose, const ResolveOptions& options,
                     const std::vector<Vector3d>& skinned, const NearPoints& near_contact,
                     const TurnedNear& turned_near, std::size_t& pairs,
                     std::vector<Vector3d>& positions) const {
    constexpr int kPleatRings = 6;
    const auto folded = pleats(rig_test->new_pairs(positions), kPleatRings);
    if (folded.empty()) return false;
    const std::size_t turned_now = turned_near(positions);
    const int damaged_now = damaged_edges(skinned, positions).second;
    std::vector<int> corner_vertices;
    for (const auto& [f, g] : folded)
      for (int face : {f, g})
        for (int v : corners[face]) corner_vertices.push_back(v);
    for (const int rings : {2, 4, 6})
      for (const int sweeps : {10, 30}) {
        // The region: rig vertices within `rings` of a pleat's corners.
        std::vector<char> in(positions.size(), 0);
        std::vector<int> region, frontier = corner_vertices, next;
        for (int v : frontier)
          if (!in[v]) {
            in[v] = 1;
            region.push_back(v);
          }
        for (int ring = 0; ring < rings; ++ring) {
          next.clear();
          for (int v : frontier)
            for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k) {
              const int n = adjacency[k];
              if (in[n] || rig_slot[n] < 0) continue;
              in[n] = 1;
              region.push_back(n);
              next.push_back(n);
            }
          frontier.swap(next);
        }
        std::vector<Vector3d> p = positions;
        std::vector<Vector3d> step(region.size());
        for (int sweep = 0; sweep < sweeps; ++sweep) {
          for (std::size_t i = 0; i < region.size(); ++i) {
            const int v = region[i];
            Vector3d mean = Vector3d::Zero();
            const int count = adjacency_start[v + 1] - adjacency_start[v];
            for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k) mean += p[adjacency[k]];
            step[i] = count ? Vector3d(0.5 * (mean / count - p[v])) : Vector3d::Zero();
          }
          for (std::size_t i = 0; i < region.size(); ++i) p[region[i]] += step[i];
        }
        const std::vector<int> around = faces_moved(region, positions, p);
        const std::size_t lost = new_pairs_with(around, positions).size();
        std::size_t n = pairs - std::min(pairs, lost) + new_pairs_with(around, p).size();
        if (n >= pairs) continue;
        // What the smoothing turned over near the contact, turned back.
        ResolveReport ignored;
        turn_back(pose, options, skinned, near_contact, n, p, ignored);
        if (n >= pairs || turned_near(p) > turned_now) continue;
        const auto [edges, damaged] = damaged_edges(skinned, p);
        if (damaged > std::max<double>(damaged_now, options.max_damaged_edges * edges)) continue;
        pairs = n;
        positions = std::move(p);
        return true;
      }
    return false;
  }

  // The faces near the contact that turn_back left turned over because turning each patch
  // back folds the skin around it into pleats (the armadillo's knee at 117k: unfolded,
  // faces a few rings apart on the inside of the knee cross), turned back all at once and
  // the pleats that makes smoothed out (smooth_pleats, round after round while it takes
  // some). For callers where only the rig moved (so the rig's test judges it all), after
  // the press (pairs left) or at the end (none). Kept where it leaves no pair by that
  // test, fewer faces turned over near the contact and the skin whole. @return how many
  // fewer faces are turned over near the contact (0: `positions` unchanged)
  template <class TurnedNear>
  std::size_t unfold_and_smooth(const Pose& pose, const ResolveOptions& options,
                                const std::vector<Vector3d>& skinned, const NearPoints& near_contact,
                                const TurnedNear& turned_near, std::vector<Vector3d>& positions) const {
    const auto motions = bone_motions(rig, pose);
    const auto turned = turned_faces_near(motions, near_contact, skinned, positions);
    if (turned.empty()) return 0;
    std::vector<Vector3d> p = positions;
    unfold(motions, contact_planes(pose, options), turned, p);
    std::size_t n = rig_test->new_pairs(p).size();
    bool smoothed = false;  // (then `n` is counted by the faces that moved)
    while (n > 0 && smooth_pleats(pose, options, skinned, near_contact, turned_near, n, p))
      smoothed = true;
    const std::size_t turned_after = n > 0 ? turned.size() : turned_near(p);
    if (turned_after >= turned.size()) return 0;
    const int damaged_now = damaged_edges(skinned, positions).second;
    const auto [edges, damaged] = damaged_edges(skinned, p);
    if (damaged > std::max<double>(damaged_now, options.max_damaged_edges * edges)) return 0;
    // (the count kept by the faces that moved, confirmed by the whole test)
    if (smoothed && !rig_test->new_pairs(p).empty()) return 0;
    positions = std::move(p);
    return turned.size() - turned_after;
  }

  // The skin the pose carried into another part (as the deform posed it, and as the pose
  // stage left it, which may have turned the limb away from where it went in) brought to
  // meet the other side (meet.h), where `positions` hold no new pair. A round may add no
  // pair, turn no face over and stretch no edge past 2x or half (against `skinned`) that
  // was not so before it; what it did, it names for the next try to hold. @return the
  // rig's new pairs at `positions` after it (the meeting runs only where there are none)
  std::size_t meet_sides(const std::vector<RigidMotion>& motions,
                         const std::vector<Vector3d>& input_positions,
                         const std::vector<std::pair<int, int>>& input_pairs,
                         const std::vector<Vector3d>& skinned,
                         const std::vector<std::pair<int, int>>& skinned_pairs,
                         std::vector<Vector3d>& positions, ResolveReport& report) const {
    const auto at_baseline = rig_test->baseline(positions);
    const auto pairs_at = rig_test->new_pairs(*at_baseline, positions, {});
    if (!pairs_at.empty()) return pairs_at.size();
    const std::vector<Vector3d> at = positions;
    const MeshGraph graph{corners, adjacency_start, adjacency, face_start, vertex_faces};
    auto went_in_at = [&](const std::vector<std::pair<int, int>>& contact_pairs,
                          const std::vector<Vector3d>& p) {
      std::vector<int> candidates;
      for (const auto& [f, g] : contact_pairs)
        for (int face : {f, g})
          for (int v : corners[face]) candidates.push_back(v);
      return went_into_another_part(graph, candidates, p, rig.radius, 1.0);
    };
    auto went_in = went_in_at(skinned_pairs, skinned);
    if (skinned != input_positions) {
      const auto before_pose = went_in_at(input_pairs, input_positions);
      went_in.insert(went_in.end(), before_pose.begin(), before_pose.end());
      std::sort(went_in.begin(), went_in.end());
      went_in.erase(std::unique(went_in.begin(), went_in.end()), went_in.end());
    }
    std::vector<char> on_rig(positions.size(), 0);
    for (int v : rig.vertices) on_rig[v] = 1;
    auto turned = [&](int f, const std::vector<Vector3d>& p) {
      const auto& c = corners[f];
      return (p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]).dot(wanted_normal(motions, f)) < 0;
    };
    auto torn = [&](int v, int w, const std::vector<Vector3d>& p) {
      const double was = (skinned[v] - skinned[w]).norm(), is = (p[v] - p[w]).norm();
      return was > 0 && (is > 2 * was || is < 0.5 * was);
    };
    auto judge = [&](const std::vector<Vector3d>& p) {
      MeetVerdict verdict;
      const auto moved_faces = faces_moved(rig.vertices, at, p);
      for (const auto& [f, g] : rig_test->new_pairs(*at_baseline, p, moved_faces))
        for (int face : {f, g})
          for (int v : corners[face]) verdict.hold.push_back(v);
      for (int f : moved_faces)
        if (turned(f, p) && !turned(f, at))
          for (int v : corners[f]) verdict.hold.push_back(v);
      for (int v : rig.vertices) {
        if (p[v] == at[v]) continue;
        for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k) {
          const int w = adjacency[k];
          if (torn(v, w, p) && !torn(v, w, at)) {
            verdict.hold.push_back(v);
            verdict.hold.push_back(w);
          }
        }
      }
      verdict.accepted = verdict.hold.empty();
      return verdict;
    };
    report.meet = meet(graph, on_rig, went_in, rig.radius, MeetOptions{}, judge, positions);
    if (positions == at) return 0;
    return rig_test->new_pairs(*at_baseline, positions, faces_moved(rig.vertices, at, positions)).size();
  }

  // The faces with a corner among `vertices` that is not where it was (sorted, once each).
  std::vector<int> faces_moved(const std::vector<int>& vertices, const std::vector<Vector3d>& from,
                               const std::vector<Vector3d>& to) const {
    std::vector<int> faces;
    for (int v : vertices)
      if (from[v] != to[v])
        for (auto f : mesh.vf_range(VertexHandle(v))) faces.push_back(f.idx());
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    return faces;
  }

  // The corners of `pairs` added to the report's contact vertices (sorted, once each).
  void add_contact_vertices(const std::vector<std::pair<int, int>>& pairs,
                            ResolveReport& report) const {
    auto& c = report.contact_vertices;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int v : corners[face]) c.push_back(v);
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }

  double ring_arc(int i) const {
    return i < static_cast<int>(rig.cut_arc.size()) ? rig.cut_arc[i] : rig.joint_arc.back();
  }

  // The least depths of a (posed) with_tip cylinder: none but in the part beyond the tip,
  // which is no cylinder (a hand is flatter than its wrist): there only what is deep counts.
  std::vector<double> tip_depths(const CutCylinder& c) const {
    std::vector<double> least(c.bounds.size(), 0);
    if (c.rings.size() > rest.rings.size() && !least.empty())
      least.back() = kTipDepth * c.rings.back().radius;
    return least;
  }

  // (`tip`: with the part beyond the tip cut)
  Detection detection(const Pose& pose, const std::vector<Vector3d>& positions,
                      bool tip = false) const {
    const CutCylinder posed = posed_cylinder(rig, tip ? with_tip : rest, pose);
    auto d = detect(posed, positions, still, tip ? tip_depths(posed) : std::vector<double>{});
    const auto& entered = tip ? entered_tip_at_rest : entered_at_rest;
    std::erase_if(d.penetrating, [&](const Penetration& p) { return entered[p.vertex]; });
    d.max_depth = 0;
    for (const auto& p : d.penetrating) d.max_depth = std::max(d.max_depth, p.depth);
    return d;
  }

  // Influences as (bone, weight) pairs, bone -1 the fixed mesh: what carry_together gives a
  // vertex in place of the rig's.
  using Blend = std::vector<std::pair<int, double>>;

  // The rest mesh's own crossings carried along (`crossings`, CarriedFromInput) carried
  // rigidly instead. Where two sheets cross at rest (at a crotch, one in the limb and one
  // in the band behind its root cut) and the pose moves them by weights that differ there,
  // their line of crossing slides onto other faces; moved alike, it stays on the faces it
  // crossed at rest. So each of the rig's vertices within kCarriedRings + 1 rings of a
  // carried pair's faces (which holds the rest pair it came from) takes the mean of the
  // influences of the rig's vertices within a distance rho of it at rest (by a smooth
  // fall-off, both sheets of a crossing alike), and further out the influences blend back
  // to their own (smoothly, by the ring); each is skinned again with them (dual
  // quaternions, as the skin). rho is k times the carried faces' mean edge length, the
  // blend 3k rings wide, for k = 1, 2, 4, 8 until a try is kept: one that leaves fewer of
  // the rig's new pairs than `pairs_now` (each a carried one), no more of its faces turned
  // over, and no more edges past 2x or half of their length at `skinned` than there were
  // (or than max_damaged_edges of them); where none is, the same tries again with what each
  // turned over near the crossings turned back (turn_back) before it is judged. Each try is
  // tested against `baseline` (the rig test's at `skinned`) by the faces it moved.
  // `weights` holds what earlier calls gave (empty: the rig's own) and is updated.
  // @return the vertices moved (0: no try kept)
  int carry_together(const Pose& pose, const ResolveOptions& options,
                     const std::vector<std::pair<int, int>>& crossings,
                     const std::vector<Vector3d>& skinned, std::size_t pairs_now,
                     const SelfIntersections::Baseline& baseline,
                     std::vector<Blend>& weights, std::vector<Vector3d>& positions) const {
    auto own = [&](int v, auto&& visit) {
      if (!weights[v].empty()) {
        for (const auto& [bone, w] : weights[v]) visit(bone, w);
        return;
      }
      const skeleton::Influences& inf = rig.influences[rig_slot[v]];
      for (int i = 0; i < inf.count; ++i) visit(inf.bone[i], inf.weight[i]);
    };
    const auto motions = bone_motions(rig, pose);
    const auto duals = dq::to_duals(motions);
    const std::size_t turned_now = turned_faces(motions, positions).size();
    const NearPoints near = near_pairs(crossings, skinned);
    const int damaged_now = damaged_edges(skinned, positions).second;
    double edge_sum = 0;
    int edge_count = 0;
    for (const auto& [f, g] : crossings)
      for (int face : {f, g})
        for (int i = 0; i < 3; ++i, ++edge_count)
          edge_sum += (rest_points[corners[face][i]] - rest_points[corners[face][(i + 1) % 3]]).norm();
    if (edge_count == 0 || !(edge_sum > 0)) return 0;
    // k = 1, 2, 4, 8 as the try is; then again, turning back.
    for (int attempt = 0; attempt < 8; ++attempt) {
      const bool unfolding = attempt >= 4;
      const int spread = 1 << (attempt % 4);
      const double rho = spread * edge_sum / edge_count;
      const int core = kCarriedRings + 1, fade = 3 * spread;
      const auto ring = rings_from(crossings, core + fade);
      std::vector<int> region;
      for (int v : rig.vertices)
        if (ring[v] >= 0) region.push_back(v);
      // The region at rest in cells rho wide.
      std::map<std::array<std::int64_t, 3>, std::vector<int>> cells;
      auto cell = [&](const Vector3d& x) {
        return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(x.x() / rho)),
                                           static_cast<std::int64_t>(std::floor(x.y() / rho)),
                                           static_cast<std::int64_t>(std::floor(x.z() / rho))};
      };
      for (int v : region) cells[cell(rest_points[v])].push_back(v);
      std::vector<Vector3d> p = positions;
      std::vector<int> moved;
      std::vector<std::pair<int, Blend>> given;
      Blend blend;
      auto add = [&](int bone, double w) {
        for (auto& b : blend)
          if (b.first == bone) {
            b.second += w;
            return;
          }
        blend.emplace_back(bone, w);
      };
      for (int v : region) {
        blend.clear();
        double total = 0;
        const auto c = cell(rest_points[v]);
        for (std::int64_t dx = -1; dx <= 1; ++dx)
          for (std::int64_t dy = -1; dy <= 1; ++dy)
            for (std::int64_t dz = -1; dz <= 1; ++dz) {
              const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
              if (it == cells.end()) continue;
              for (int u : it->second) {
                const double d2 = (rest_points[u] - rest_points[v]).squaredNorm() / (rho * rho);
                if (d2 >= 1) continue;
                const double w = (1 - d2) * (1 - d2);
                total += w;
                own(u, [&](int bone, double x) { add(bone, w * x); });
              }
            }
        // (from 1 at the core to 0 a ring past the region, where nothing moves)
        const double s = ring[v] <= core ? 1.0 : 1.0 - double(ring[v] - core) / (fade + 1);
        const double t = s * s * (3 - 2 * s);
        for (auto& b : blend) b.second *= t / total;
        own(v, [&](int bone, double x) { add(bone, (1 - t) * x); });
        // The change the new influences make, on top of where v is (whichever way the skin
        // blends, and what an earlier turn-back did kept).
        Blend mine;
        own(v, [&](int bone, double x) { mine.emplace_back(bone, x); });
        auto skinned_by = [&](const Blend& b) {
          return dq::blend(
              duals, static_cast<int>(b.size()), [&](int i) { return b[i].first; },
              [&](int i) { return b[i].second; }, rest_points[v]);
        };
        p[v] = positions[v] + (skinned_by(blend) - skinned_by(mine));
        if (p[v] == positions[v]) continue;
        moved.push_back(v);
        given.emplace_back(v, blend);
      }
      if (moved.empty()) continue;
      auto found = rig_test->new_pairs(baseline, p, faces_moved(rig.vertices, skinned, p));
      if (turned_faces(motions, p).size() > turned_now) {
        // Where no try is kept as it is, what the carrying turned over near the crossings
        // is turned back where that adds no pair, and the try judged with it.
        if (!unfolding) continue;
        std::size_t n = found.size();
        ResolveReport ignored;
        if (turn_back(pose, options, skinned, near, n, p, ignored))
          found = rig_test->new_pairs(baseline, p, faces_moved(rig.vertices, skinned, p));
        if (turned_faces(motions, p).size() > turned_now) continue;
      }
      if (found.size() >= pairs_now || carried_count(found) < static_cast<int>(found.size()))
        continue;  // (no pair that is not a carried one either)
      const auto [edges, damaged] = damaged_edges(skinned, p);
      if (damaged > std::max<double>(damaged_now, options.max_damaged_edges * edges)) continue;
      int changed = 0;
      for (int v : rig.vertices) changed += p[v] != positions[v];
      positions = std::move(p);
      for (auto& [v, b] : given) weights[v] = std::move(b);
      return changed;
    }
    return 0;
  }

  // Per vertex, its rings (edges) from the nearest corner of a face of `pairs`, up to
  // `most` (-1 beyond).
  std::vector<int> rings_from(const std::vector<std::pair<int, int>>& pairs, int most) const {
    std::vector<int> ring(rest_points.size(), -1), frontier, next;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int v : corners[face])
          if (ring[v] < 0) {
            ring[v] = 0;
            frontier.push_back(v);
          }
    for (int d = 1; d <= most; ++d) {
      next.clear();
      for (int v : frontier)
        for (int k = adjacency_start[v]; k < adjacency_start[v + 1]; ++k)
          if (ring[adjacency[k]] < 0) {
            ring[adjacency[k]] = d;
            next.push_back(adjacency[k]);
          }
      frontier.swap(next);
    }
    return ring;
  }

  // Within two limb radii of the corners of `pairs`, where `at` has them.
  NearPoints near_pairs(const std::vector<std::pair<int, int>>& pairs,
                        const std::vector<Vector3d>& at) const {
    std::vector<Vector3d> contact;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int v : corners[face]) contact.push_back(at[v]);
    return NearPoints(contact, 2 * rig.radius);
  }

  // The rig's faces turned over at `p` with every corner within two limb radii of the
  // contact (`near`), where `at` has them.
  std::size_t turned_near(const std::vector<RigidMotion>& motions, const NearPoints& near,
                          const std::vector<Vector3d>& at, const std::vector<Vector3d>& p) const {
    return turned_faces_near(motions, near, at, p).size();
  }

  // The faces turned over at `p` within two limb radii of the contact (every corner, at
  // `at`, as `near` measures them).
  std::vector<int> turned_faces_near(const std::vector<RigidMotion>& motions, const NearPoints& near,
                                     const std::vector<Vector3d>& at,
                                     const std::vector<Vector3d>& p) const {
    auto turned = turned_faces(motions, p);
    const double reach = 2 * rig.radius;
    std::erase_if(turned, [&](int f) {
      for (int v : corners[f])
        if (!(near.distance(at[v], reach) < reach)) return true;
      return false;
    });
    return turned;
  }

  // How many of `pairs` (new to the input) are the rest's own crossings carried along.
  int carried_count(const std::vector<std::pair<int, int>>& pairs) const {
    return carried->count(pairs);
  }

  ContactMeasure measure(const Detection& d, std::size_t pairs) const {
    ContactMeasure m;
    m.intersecting_face_pairs = static_cast<int>(pairs);
    m.penetrating_vertices = static_cast<int>(d.penetrating.size());
    m.folds = static_cast<int>(d.folds.size());
    m.max_depth = d.max_depth;
    return m;
  }

  // Stage 1's contacts for a detection: the deepest few penetrations of each segment, and
  // each fold's nearest points.
  void add_contacts(const Detection& d, const CutCylinder& posed, const ResolveOptions& options,
                    std::map<std::pair<int, int>, Contact>& contacts) const {
    constexpr std::size_t per_segment = 8;
    std::map<int, std::vector<const Penetration*>> by_segment;
    for (const auto& p : d.penetrating) by_segment[p.segment].push_back(&p);
    for (auto& [segment, list] : by_segment) {
      std::sort(list.begin(), list.end(),
                [](const Penetration* a, const Penetration* b) { return a->depth > b->depth; });
      if (list.size() > per_segment) list.resize(per_segment);
      for (const Penetration* p : list) {
        const CutRing &a = posed.rings[segment], &b = posed.rings[segment + 1];
        const Vector3d axis = b.centre - a.centre;
        const double t = std::clamp(
            (rest_points[p->vertex] - a.centre).dot(axis) / std::max(axis.squaredNorm(), 1e-300),
            0.0, 1.0);
        Contact c;
        c.point = rest_points[p->vertex];
        c.axis = {with_tip.rings[segment].centre, with_tip.rings[segment + 1].centre};
        c.axis_influences = {ring_influences[segment], ring_influences[segment + 1]};
        c.clearance = pose_clearance(options) * ((1 - t) * a.radius + t * b.radius);
        contacts[{p->vertex, segment}] = c;
      }
    }
    for (const auto& [i, j] : d.folds) {
      const double t = closest_segment_parameters(posed.rings[i].centre, posed.rings[i + 1].centre,
                                                  posed.rings[j].centre, posed.rings[j + 1].centre)
                           .second;
      Contact c;
      c.point = (1 - t) * with_tip.rings[j].centre + t * with_tip.rings[j + 1].centre;
      c.point_influences =
          skeleton::influences_at(rig, (1 - t) * ring_arc(j) + t * ring_arc(j + 1));
      c.axis = {with_tip.rings[i].centre, with_tip.rings[i + 1].centre};
      c.axis_influences = {ring_influences[i], ring_influences[i + 1]};
      const double ri = 0.5 * (posed.rings[i].radius + posed.rings[i + 1].radius);
      const double rj = 0.5 * (posed.rings[j].radius + posed.rings[j + 1].radius);
      c.clearance = pose_clearance(options) * (ri + rj);
      contacts[{-1 - i, j}] = c;
    }
  }

};

Resolver::Resolver(const BvhDevice& device, const Mesh& mesh,
                   const selection::Selection& selection, const skeleton::Rig& rig)
    : impl_(std::make_unique<Impl>(device, mesh, selection, rig)) {}

Resolver::~Resolver() = default;

std::vector<std::pair<int, int>> Resolver::new_face_pairs(
    const std::vector<Vector3d>& positions) const {
  return impl_->rig_test->new_pairs(positions);
}

ContactMeasure Resolver::measure(const Pose& pose, const std::vector<Vector3d>& positions) const {
  return impl_->measure(impl_->detection(pose, positions),
                        impl_->rig_test->new_pairs(positions).size());
}

void Resolver::Impl::pose_stage(const std::vector<Target>& targets,
                                const ResolveOptions& options, Pose& pose,
                                std::vector<Vector3d>& positions, ResolveReport& report) const {
  const Impl& m = *this;
  const bool contact = report.before.penetrating_vertices > 0 || report.before.folds > 0 ||
                       report.before.intersecting_face_pairs > 0;
  if (options.pose && contact && !targets.empty()) {
    std::map<std::pair<int, int>, Contact> contacts;
    Pose freed = pose;
    // (with the part beyond the tip: a hand the arm carries into the body is kept clear
    // too)
    Detection d = m.detection(pose, positions, true);
    std::vector<Vector3d> skinned;
    for (int round = 0; round < options.pose_rounds; ++round) {
      if (d.penetrating.empty() && d.folds.empty()) break;
      m.add_contacts(d, posed_cylinder(m.rig, m.with_tip, freed), options, contacts);
      FitOptions fo;
      fo.twist = options.pose_twist;
      for (const auto& [key, c] : contacts) fo.contacts.push_back(c);
      Pose next = pose;  // from the fitted pose: the depth regulariser keeps to it
      if (!fit_pose(m.rig, targets, next, fo).ok()) break;
      freed = next;
      m.skin_at(freed, skinned, options);
      d = m.detection(freed, skinned, true);
    }
    report.contacts = static_cast<int>(contacts.size());
    // As much of the contact-free pose as the budget allows (the loss grows with the
    // blend): in each target's view, the skeleton's fit, then each part's silhouette,
    // which the skeleton does not see (a part turned about its bone, the part beyond the
    // tip). The silhouette is measured only at the blend the fit allows, and where that is
    // over the budget the blend is sought again below it with both.
    auto fit_loss = [&](const Pose& p) {
      double worst = 0;
      for (std::size_t v = 0; v < targets.size(); ++v)
        worst =
            std::max(worst, measure_fit(m.rig, p, targets[v]).rms_px - report.fit_before[v].rms_px);
      return worst;
    };
    const double budget = options.max_fit_loss_px;
    // The most of the way from `pose` toward `freed` (up to `most`, unless that is known to
    // be over) within the budget.
    auto most_within = [&](const auto& loss, double most, bool most_is_over) {
      if (!most_is_over && loss(blend(pose, freed, most)) <= budget) return most;
      double lo = 0, hi = most;
      for (int k = 0; k < 12; ++k) {
        const double mid = 0.5 * (lo + hi);
        (loss(blend(pose, freed, mid)) <= budget ? lo : hi) = mid;
      }
      return lo;
    };
    double lo = 0;
    if (!contacts.empty()) {  // (none: nothing for the pose to keep clear, it stays)
      lo = most_within(fit_loss, 1.0, false);
      if (lo > 0) {
        const SilhouetteParts parts = m.silhouette_parts(targets, pose, options);
        auto silhouette = [&](const Pose& p) {
          return m.silhouette_moved_at(parts, p, options, budget);
        };
        report.silhouette_moved_px = silhouette(blend(pose, freed, lo));
        if (report.silhouette_moved_px > budget) {
          lo = most_within([&](const Pose& p) { return std::max(fit_loss(p), silhouette(p)); }, lo,
                           true);
          report.silhouette_moved_px = lo > 0 ? silhouette(blend(pose, freed, lo)) : 0;
        }
      }
    }
    report.pose_blend = lo;
    if (lo > 0) {
      pose = blend(pose, freed, lo);
      m.skin_at(pose, positions, options);
    }
  }
}

std::size_t Resolver::Impl::surface_stage(const Pose& pose, const ResolveOptions& options,
                                          std::vector<Vector3d>& positions,
                                          ResolveReport& report,
                                          const SelfIntersections::Baseline* from,
                                          const std::vector<Vector3d>& from_at) const {
  const Impl& m = *this;
  // The faces that may move: the rig's, and those of the rest of the mesh near the posed
  // limb (a step's spread never leaves them).
  const auto t2 = std::chrono::steady_clock::now();
  const double r = m.rig.radius;
  const double reach = options.falloff * r;
  const CutCylinder posed = posed_cylinder(m.rig, m.rest, pose);
  // 1: the rest of the mesh, 2: the limb, 3: the rest of the mesh where it joins the limb
  std::vector<char> movable(positions.size(), 0);
  {
    std::vector<Eigen::AlignedBox3d> zones;
    for (const auto& b : posed.bounds)
      zones.emplace_back(b.min().array() - (reach + r), b.max().array() + (reach + r));
    Eigen::AlignedBox3d tip;
    for (int v : m.rig.tip_vertices) tip.extend(positions[v]);
    if (!tip.isEmpty()) zones.emplace_back(tip.min().array() - reach, tip.max().array() + reach);
    // The rest of the mesh around the root cut is where limb and body join: it is never
    // pushed out of the limb (that tore the joint), only smoothed with the limb where the
    // two fold over each other.
    const auto& root_ring = m.rest.rings.front();
    auto at_joint = [&](int v) {
      for (const auto& p : root_ring.polygon)
        if ((m.rest_points[v] - p).squaredNorm() < 2.25 * r * r) return true;
      return false;
    };
    for (int v : m.still)
      for (const auto& z : zones)
        if (z.contains(positions[v])) {
          movable[v] = at_joint(v) ? 3 : 1;
          break;
        }
    for (int v : m.rig.vertices)
      if (m.limb_segment[v] >= 0) movable[v] = 2;
  }
  std::vector<int> zone_faces;
  for (std::size_t f = 0; f < m.corners.size(); ++f)
    for (int v : m.corners[f])
      if (movable[v]) {
        zone_faces.push_back(static_cast<int>(f));
        break;
      }
  // Its test's moving faces are those and the rig's (the band behind the root cut moves
  // with the first bone where no push reaches it), so the rig test's pairs and still faces
  // serve it.
  std::vector<int> tested_faces;
  std::set_union(zone_faces.begin(), zone_faces.end(), m.rig.faces.begin(), m.rig.faces.end(),
                 std::back_inserter(tested_faces));
  const SelfIntersections zone_test(m.device, m.mesh, tested_faces, *m.rig_test);
  // Each pass moves a few vertices from `base` (the positions now): only their faces are
  // tested again.
  // (the rig's pairs from `from` where only the rig moved from rest)
  bool rest_at_rest = from != nullptr;
  for (std::size_t v = 0; v < positions.size() && rest_at_rest; ++v)
    rest_at_rest = m.rig_slot[v] >= 0 ||
                   (positions[v] == m.rest_points[v] && from_at[v] == m.rest_points[v]);
  const auto baseline =
      rest_at_rest
          ? zone_test.baseline(positions, *m.rig_test, *from,
                               m.faces_moved(m.rig.vertices, from_at, positions))
          : zone_test.baseline(positions);
  auto pairs = zone_test.new_pairs(*baseline, positions, {});
  report.timings_ms.emplace_back("surface_index", ms_since(t2));

  const auto t3 = std::chrono::steady_clock::now();
  if (options.surface && !pairs.empty()) {
    const std::size_t n = positions.size();
    const std::vector<Vector3d> base = positions;
    std::vector<Vector3d> best = positions;  // where the fewest pairs were
    auto best_pairs = pairs;
    const int segments = static_cast<int>(posed.bounds.size());
    const double gap = 6 * r;  // along the limb: a part this far on can fold onto another
    std::vector<int> candidates;
    for (std::size_t v = 0; v < n; ++v)
      if (movable[v]) candidates.push_back(static_cast<int>(v));
    std::vector<double> extra(n, 0);                   // clearance grown where pairs stay
    std::vector<Vector3d> nudge(n, Vector3d::Zero());  // steps where no segment holds it
    std::vector<Vector3d> moved(n, Vector3d::Zero());  // the displacement
    std::vector<Vector3d> pushed(n, Vector3d::Zero());  // out of the segments, where fresh
    std::vector<char> fresh(n, 0);                       // (not since nudge or extra changed)
    // The spreads kept: (vertex, fall-off) of each pinned vertex's, and per vertex the range
    // of its own there, once found (at most kKeptSpreads entries, 128 MB).
    constexpr std::size_t kNotKept = std::numeric_limits<std::size_t>::max();
    constexpr std::size_t kKeptSpreads = std::size_t{1} << 23;
    std::vector<std::pair<int, double>> spread;
    std::vector<std::pair<std::size_t, std::size_t>> spread_of(n, {kNotKept, kNotKept});
    std::vector<char> pinned(n, 0);
    std::vector<int> stamp(n, -1), grown(n, -1), queue, support;
    std::vector<double> weight(n, 0);
    std::vector<int> touched, face_touched(m.corners.size(), -1);  // the faces a pass moved
    std::size_t fewest_turned_over = pairs.size();  // the fewest pairs of a pass whose
                                                     // turned faces were tried
    int serial = 0;
    // Segments in the first half of the root's blend inside the limb barely move: where
    // they meet the rest of the mesh is the joint of limb and body, which they do not push
    // (measured from the root cut: the band behind it starts the blend before the cut).
    std::vector<char> pushes_rest(segments, 0);
    const double joint_end = 0.5 * skeleton::root_blend_width(m.rig);
    for (int i = 0; i < segments; ++i) pushes_rest[i] = m.ring_arc(i + 1) > joint_end;
    // Faces turned over against the pose's skinned mesh, of `faces` (those with a corner
    // moved from it, or more).
    auto flipped_faces = [&](const std::vector<int>& faces) {
      int count = 0;
      for (int f : faces) {
        const auto& c = m.corners[f];
        const Vector3d a = (base[c[1]] - base[c[0]]).cross(base[c[2]] - base[c[0]]);
        const Vector3d b =
            (positions[c[1]] - positions[c[0]]).cross(positions[c[2]] - positions[c[0]]);
        if (a.dot(b) <= 0) ++count;
      }
      return count;
    };
    // The faces a pass turned over against `base` turned back at `p`: each face with a
    // corner on one of them that is short of a signed area of 1% of its area at `base`,
    // along its normal there, moves those of its corners that are the turned faces' movable
    // ones the least that gives it 2% (the constraint linearised), face after face, sweep
    // after sweep, as unfold() does. @return whether none is left short
    auto unflip = [&](std::vector<Vector3d>& p) {
      constexpr int kSweeps = 50;
      constexpr double kLeastArea = 0.02;
      std::vector<int> members;
      std::vector<char> member(p.size(), 0);
      for (int f : zone_faces) {
        const auto& c = m.corners[f];
        const Vector3d a = (base[c[1]] - base[c[0]]).cross(base[c[2]] - base[c[0]]);
        const Vector3d b = (p[c[1]] - p[c[0]]).cross(p[c[2]] - p[c[0]]);
        if (a.dot(b) > 0) continue;
        for (int v : c)
          if (movable[v] && !member[v]) {
            member[v] = 1;
            members.push_back(v);
          }
      }
      if (members.empty()) return true;
      std::vector<AreaConstraint> faces;  // (wanting their normal at base)
      std::vector<char> seen_face(m.corners.size(), 0);
      for (int v : members)
        for (auto fh : m.mesh.vf_range(VertexHandle(v))) {
          if (seen_face[fh.idx()]) continue;
          seen_face[fh.idx()] = 1;
          const auto& c = m.corners[fh.idx()];
          const Vector3d a = (base[c[1]] - base[c[0]]).cross(base[c[2]] - base[c[0]]);
          if (!(a.norm() > 0)) continue;
          faces.push_back({c, a.normalized(), kLeastArea * a.norm()});
        }
      // (projected to the least area, accepted from half of it: a projection can land a
      // rounding short)
      return project_areas(
          faces, kSweeps, 0.5, [&](int v) { return member[v] != 0; }, [](int, Vector3d&) {}, p);
    };
    // Moves spread within a side: the rest of the mesh, or the limb with its joint.
    auto side = [&](int v) { return movable[v] == 0 ? 0 : movable[v] == 1 ? 1 : 2; };
    auto at_joint_face = [&](int f) {
      for (int v : m.corners[f])
        if (movable[v] == 3) return true;
      return false;
    };
    auto face_segment = [&](int f) {
      int s = -1;
      for (int v : m.corners[f]) s = std::max(s, m.limb_segment[v]);
      return s;
    };
    // Whether v lies across segment i (between its rings along the axis).
    auto within = [&](int v, int i) {
      const Vector3d axis = posed.rings[i + 1].centre - posed.rings[i].centre;
      const double t =
          (positions[v] - posed.rings[i].centre).dot(axis) / std::max(axis.squaredNorm(), 1e-300);
      return t >= 0 && t <= 1;
    };
    // Which segments may push vertex v out: for the rest of the mesh all; for the limb
    // (a fold) those at least `gap` before it along the limb (the part farther on yields).
    auto may_push = [&](int v, int segment) {
      return movable[v] == 1 ? pushes_rest[segment] != 0
                             : m.limb_arc[v] >= m.ring_arc(segment + 1) + gap;
    };
    while (true) {
      // 1. Every candidate inside a posed segment (by its clearance) goes to its surface.
      for (int u : support) {
        moved[u].setZero();
        pinned[u] = 0;
        weight[u] = 0;
      }
      support.clear();
      std::vector<int> fixed;
      for (int v : candidates) {
        // (a function of the vertex's nudge and clearance alone: computed again where
        // either changed)
        Vector3d& push = pushed[v];
        if (fresh[v]) {
          const Vector3d total = nudge[v] + push;
          if (total.squaredNorm() == 0) continue;
          moved[v] = total;
          pinned[v] = push.squaredNorm() > 0;
          weight[v] = total.norm();
          fixed.push_back(v);
          continue;
        }
        fresh[v] = 1;
        const Vector3d p = base[v] + nudge[v];
        push.setZero();
        for (int i = 0; i < segments; ++i) {
          if (!may_push(v, i)) continue;
          const CutRing &a = posed.rings[i], &b = posed.rings[i + 1];
          const double bound = std::max(a.radius, b.radius) * options.clearance + extra[v];
          if (posed.bounds[i].exteriorDistance(p) > bound) continue;
          const Vector3d axis = b.centre - a.centre;
          const double len2 = axis.squaredNorm();
          if (len2 <= 0) continue;
          const double t = (p - a.centre).dot(axis) / len2;
          if (t < 0 || t > 1) continue;
          const Vector3d off = p - (a.centre + t * axis);
          const double d = off.norm();
          const double clear = ((1 - t) * a.radius + t * b.radius) * options.clearance + extra[v];
          if (d >= clear) continue;
          const Vector3d out = d > 1e-12 ? Vector3d(off / d) : Vector3d(axis.unitOrthogonal());
          if (clear - d > push.norm()) push = (clear - d) * out;
        }
        const Vector3d total = nudge[v] + push;
        if (total.squaredNorm() == 0) continue;
        moved[v] = total;
        pinned[v] = push.squaredNorm() > 0;  // a nudge alone is relaxed with the rest
        weight[v] = total.norm();
        fixed.push_back(v);
      }
      // 2. Each pinned vertex's move spread over its side of the mesh within `reach`, by a
      //    smooth fall-off; where spreads overlap, the one of largest weighted size.
      //    (Each vertex's spread, the vertices it reaches and their fall-off, is found the
      //    first time it is pinned and kept: the mesh it spreads over is `base`.)
      //    (Up to kKeptSpreads of them in all; beyond, found again each pass.)
      for (int c : fixed) {
        support.push_back(c);
        const double size = moved[c].norm();
        auto reached = [&](int u, double w) {
          if (pinned[u]) return;
          if (weight[u] == 0) support.push_back(u);
          if (w * size > weight[u]) {
            weight[u] = w * size;
            moved[u] = w * moved[c];
          }
        };
        if (spread_of[c].first != kNotKept) {
          for (std::size_t i = spread_of[c].first; i < spread_of[c].second; ++i)
            reached(spread[i].first, spread[i].second);
          continue;
        }
        const bool keep = spread.size() < kKeptSpreads;
        const std::size_t first = spread.size();
        ++serial;
        queue.assign(1, c);
        stamp[c] = serial;
        for (std::size_t qi = 0; qi < queue.size(); ++qi) {
          const int u = queue[qi];
          if (u != c) {
            const double d = (base[u] - base[c]).norm() / reach;
            const double w = (1 - d * d) * (1 - d * d);
            reached(u, w);
            if (keep) spread.emplace_back(u, w);
          }
          for (int k = m.adjacency_start[u]; k < m.adjacency_start[u + 1]; ++k) {
            const int nb = m.adjacency[k];
            if (stamp[nb] == serial || side(nb) != side(c) || (base[nb] - base[c]).norm() >= reach)
              continue;
            stamp[nb] = serial;
            queue.push_back(nb);
          }
        }
        if (keep) spread_of[c] = {first, spread.size()};
      }
      // 3. Relaxation of the displacement of the unpinned ones, so the moved part meets the
      //    still one without a crease.
      for (int sweep = 0; sweep < options.relax; ++sweep) {
        std::vector<Vector3d> next(support.size());
        for (std::size_t i = 0; i < support.size(); ++i) {
          const int u = support[i];
          next[i] = moved[u];
          if (pinned[u]) continue;
          Vector3d sum = Vector3d::Zero();
          int count = 0;
          for (int k = m.adjacency_start[u]; k < m.adjacency_start[u + 1]; ++k) {
            const int nb = m.adjacency[k];
            if (side(nb) != side(u)) continue;
            sum += moved[nb];
            ++count;
          }
          if (count) next[i] = 0.5 * moved[u] + 0.5 * sum / count;
        }
        for (std::size_t i = 0; i < support.size(); ++i) moved[support[i]] = next[i];
      }
      for (int v : candidates) positions[v] = base[v] + moved[v];
      touched.clear();
      ++serial;  // (a mark of its own: the spreads above may all have been found before)
      for (int u : support)
        if (positions[u] != base[u])
          for (auto f : m.mesh.vf_range(VertexHandle(u)))
            if (face_touched[f.idx()] != serial) {
              face_touched[f.idx()] = serial;
              touched.push_back(f.idx());
            }
      std::sort(touched.begin(), touched.end());
      pairs = zone_test.new_pairs(*baseline, positions, touched);
      bool unflipped = flipped_faces(touched) == 0;
      if (!unflipped && pairs.size() < fewest_turned_over) {
        // Fewer pairs than any pass before, but faces turned over: turned back, if that
        // keeps fewer pairs than the best state (tried once for each such pass, not again
        // for each pass that only repeats one).
        fewest_turned_over = pairs.size();
        std::vector<Vector3d> p = positions;
        if (unflip(p)) {
          const auto unflipped_faces = m.faces_moved(candidates, base, p);
          auto unflipped_pairs = zone_test.new_pairs(*baseline, p, unflipped_faces);
          if (unflipped_pairs.size() < best_pairs.size()) {
            positions = std::move(p);
            pairs = std::move(unflipped_pairs);
            // (by the stage's own test, as every pass)
            unflipped = flipped_faces(unflipped_faces) == 0;
          }
        }
      }
      if (unflipped && pairs.size() < best_pairs.size()) {
        best_pairs = pairs;
        for (int v : candidates) best[v] = positions[v];
        report.best_pass = report.passes;
      }
      if (pairs.empty() || report.passes >= std::min(options.max_passes, kMaxResolvePasses)) break;
      if (options.stall_passes > 0 && report.passes - report.best_pass >= options.stall_passes) {
        report.stalled = true;  // no fewer pairs for so many passes: more would not help
        break;
      }
      ++report.passes;
      if (options.progress) ++*options.progress;
      if (report.passes == 1) m.add_contact_vertices(pairs, report);
      // 4. Where pairs stay, the side that yields is pushed further. Against the limb, the
      //    rest of the mesh yields where a segment holds it (its clearance grows); where
      //    none does (at the root, where limb and body meet, or beyond the tip) the limb
      //    yields toward its own axis. In a fold the part farther along the limb yields.
      for (const auto& [f, g] : pairs) {
        const int sf = face_segment(f), sg = face_segment(g);
        if (sf < 0 && sg < 0) continue;  // two faces of the rest: nothing of the limb
        const int limb_face = sf >= 0 && (sg < 0 || sf > sg) ? f : g;
        const int other = limb_face == f ? g : f;
        const int ls = face_segment(limb_face), os = face_segment(other);
        bool held = false;
        for (int v : m.corners[other]) {
          if (!movable[v] || grown[v] == report.passes) continue;
          if (os >= 0 ? false : (!pushes_rest[ls] || !within(v, ls))) continue;
          grown[v] = report.passes;  // once per pass
          extra[v] += options.step * r;
          fresh[v] = 0;
          held = true;
        }
        if (held) continue;
        // (At the joint: the limb's own faces there, not its tip come round onto the body.)
        const double limb_face_arc = m.limb_arc[m.corners[limb_face][0]];
        if ((os >= 0 && limb_face_arc < m.ring_arc(os + 1) + gap) ||
            (at_joint_face(other) && limb_face_arc < gap)) {
          // A crease of the limb (the inside of a sharp bend folding over, at a joint or
          // where the limb meets the body): both faces smoothed, each corner and its
          // neighbours toward the mean of theirs.
          std::vector<int> ring;  // the corners and their neighbours
          for (int face : {f, g})
            for (int v : m.corners[face]) {
              ring.push_back(v);
              for (int k = m.adjacency_start[v]; k < m.adjacency_start[v + 1]; ++k)
                ring.push_back(m.adjacency[k]);
            }
          for (int v : ring) {
            if (side(v) != 2 || grown[v] == report.passes) continue;
            grown[v] = report.passes;
            Vector3d mean = Vector3d::Zero();
            int count = 0;
            for (int k = m.adjacency_start[v]; k < m.adjacency_start[v + 1]; ++k) {
              mean += positions[m.adjacency[k]];
              ++count;
            }
            if (count) nudge[v] += mean / count - positions[v];
            fresh[v] = 0;
          }
          continue;
        }
        for (int v : m.corners[limb_face]) {
          if (movable[v] != 2 || grown[v] == report.passes) continue;
          grown[v] = report.passes;
          const int own = m.limb_segment[v];
          Vector3d dir;
          if (os >= 0) {  // a fold: off the other part's axis
            dir = segment_radial(positions[v], posed.rings[os].centre, posed.rings[os + 1].centre);
          } else {  // against the rest of the mesh: toward its own axis
            dir = -segment_radial(positions[v], posed.rings[own].centre, posed.rings[own + 1].centre);
          }
          nudge[v] += options.step * r * dir;
          fresh[v] = 0;
        }
      }
    }
    // The passes end where the fewest pairs were with no triangle flipped: never worse
    // than the start.
    if (pairs.size() > best_pairs.size() || flipped_faces(m.faces_moved(candidates, base, positions)) > 0) {
      pairs = best_pairs;
      for (int v : candidates) positions[v] = best[v];
    }
    for (int v : candidates) {
      const double d = (positions[v] - base[v]).norm();
      if (d <= 0) continue;
      ++report.moved_vertices;
      report.max_move = std::max(report.max_move, d);
    }
  }
  report.timings_ms.emplace_back("surface", ms_since(t3));
  return pairs.size();
}

int most_progress(const ResolveOptions& options) {
  // (a resolve, its creases again in each way the pose is tried again without the pushes,
  // and the resolve again without the pose stage)
  return (2 + static_cast<int>(kPoseTries.size())) *
             (kCreaseWays + static_cast<int>(kTighter.size())) +
         4 * std::clamp(options.max_passes, 0, kMaxResolvePasses);
}

ResolveReport Resolver::resolve(const std::vector<Target>& targets, Pose& pose,
                                std::vector<Vector3d>& positions,
                                const ResolveOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Pose input_pose = pose;
  const std::vector<Vector3d> input_positions = positions;
  ResolveReport report = impl_->resolve_once(targets, pose, positions, options);
  // Where pairs are left and the pose stage had contacts to keep clear, it is tried again
  // (kPoseTries: with the deform's twist weight, then with the cylinders kept clearer), each
  // from the input and without the pushes (they are what takes the time where a resolve
  // ends with pairs); the first of those that leaves no pair is kept.
  for (const PoseTry& way : kPoseTries) {
    if (report.resolved || !options.pose || targets.empty() || report.contacts == 0) break;
    ResolveOptions again = options;
    if (way.clearance > 0) {
      if (!(way.clearance > pose_clearance(options))) continue;
      again.pose_clearance = way.clearance;  // (the pushes keep the caller's)
    }
    if (way.deform_twist) {
      if (options.pose_twist == FitOptions().twist) continue;
      again.pose_twist = FitOptions().twist;
    }
    again.max_passes = 0;
    Pose p = input_pose;
    std::vector<Vector3d> q = input_positions;
    ResolveReport r = impl_->resolve_once(targets, p, q, again);
    ++report.pose_tries;
    if (r.resolved) {
      r.pose_tries = report.pose_tries;
      pose = std::move(p);
      positions = std::move(q);
      report = std::move(r);
    }
  }
  // Keeping the limb's contacts clear, the pose can carry skin off the limb (the band
  // behind its root cut) into the rest of the mesh, where the pushes, which move the rest
  // out of the limb, cannot part them (a helper's leg swung into the other leg: its pose
  // moved the band into a hand resting on the back, 189 -> 17 pairs; the surface alone
  // 189 -> 3). So where pairs are left after a pose that moved, and one the input lacked
  // has no face of the limb, the surface stage alone is tried from the input, kept where
  // it leaves fewer pairs.
  auto off_the_limb_made = [&] {
    const auto left = impl_->rig_test->new_pairs(positions);
    const auto had = impl_->rig_test->new_pairs(input_positions);
    const auto made = new_pairs(had, left);
    int off = 0;
    for (const auto& [f, g] : made) off += !impl_->of_limb(f) && !impl_->of_limb(g);
    return off > 0;
  };
  if (!report.resolved && options.pose && options.surface && report.pose_blend > 0 &&
      off_the_limb_made()) {
    ResolveOptions surface_only = options;
    surface_only.pose = false;
    Pose p = input_pose;
    std::vector<Vector3d> q = input_positions;
    ResolveReport r = impl_->resolve_once(targets, p, q, surface_only);
    ++report.pose_tries;
    if (r.after.intersecting_face_pairs < report.after.intersecting_face_pairs) {
      r.pose_tries = report.pose_tries;
      r.pose_dropped = true;
      pose = std::move(p);
      positions = std::move(q);
      report = std::move(r);
    }
  }
  // How far the resolved mesh moved each part's silhouette in each target's view from the
  // mesh as it came (the pose stage's share is bounded by the budget; the surface's moves
  // near the contact are measured, not bounded).
  if (!targets.empty() && !report.nothing_to_resolve && positions != input_positions) {
    const auto parts = impl_->silhouette_parts(targets, input_pose, options);
    report.silhouette_after_px = impl_->silhouette_moved_at(parts, positions, 0);
  }
  if (report.pose_tries > 0) {
    // (the kept resolve's own stages, the time of those not kept, and the whole resolve's)
    double kept_ms = 0;
    for (const auto& [name, ms] : report.timings_ms)
      if (name == "total") kept_ms = ms;
    std::erase_if(report.timings_ms, [](const auto& t) { return t.first == "total"; });
    const double total = ms_since(t0);
    report.timings_ms.emplace_back("not_kept", total - kept_ms);
    report.timings_ms.emplace_back("total", total);
  }
  return report;
}

ResolveReport Resolver::Impl::resolve_once(const std::vector<Target>& targets, Pose& pose,
                                           std::vector<Vector3d>& positions,
                                           const ResolveOptions& options) const {
  const Impl& m = *this;
  const auto t0 = std::chrono::steady_clock::now();
  ResolveReport report;
  report.clearance = pose_clearance(options);
  report.pose_twist = options.pose_twist;
  const Pose input_pose = pose;
  const std::vector<Vector3d> input_positions = positions;
  for (const auto& t : targets) report.fit_before.push_back(measure_fit(m.rig, pose, t));
  const Detection first = m.detection(pose, positions);
  // Where a crease may be pressed, its ways test only what they move against a baseline:
  // the input's, when the pose stage leaves the skinned mesh as it came.
  const bool crease_tried = options.surface && options.crease_bend_deg > 0;
  const auto input_baseline = crease_tried
                                  ? m.rig_test->baseline(positions)
                                  : std::shared_ptr<const SelfIntersections::Baseline>();
  const auto input_pairs = input_baseline ? m.rig_test->new_pairs(*input_baseline, positions, {})
                                          : m.rig_test->new_pairs(positions);
  report.before = m.measure(first, input_pairs.size());
  report.before.carried_from_rest = m.carried_count(input_pairs);
  report.timings_ms.emplace_back("detect", ms_since(t0));
  const ResolveReport at_start = report;
  if (report.before.intersecting_face_pairs == 0) {
    // No face pair the input lacked, by the exact test: nothing to resolve, and nothing
    // moves, whatever the cylinders say (vertices inside a posed cylinder with no face
    // crossing are a near contact: the cylinder is the limb's outline, not its skin).
    report.nothing_to_resolve = true;
    report.after = report.before;
    report.resolved = true;
    report.fit_after = report.fit_before;
    report.timings_ms.emplace_back("total", ms_since(t0));
    return report;
  }

  if (options.surface && report.before.carried_from_rest == report.before.intersecting_face_pairs) {
    // Every new pair is the rest mesh's own crossings carried along: the pose made no
    // contact, so neither stage runs (the pose stays as it came); the crossings are carried
    // rigidly instead, where that leaves fewer pairs.
    const auto t = std::chrono::steady_clock::now();
    // Carried, then what the skin turned over near the crossings turned back where that
    // adds no pair but carried ones, which the next carrying takes; so a few times over,
    // and the best state kept (the fewest pairs, then the fewest faces turned over).
    const NearPoints near = m.near_pairs(input_pairs, input_positions);
    const auto motions = bone_motions(m.rig, pose);
    auto left = input_pairs;
    std::vector<Impl::Blend> weights(positions.size());
    // Each state tested against the input's by the faces it moved.
    const auto carry_base = input_baseline ? input_baseline : m.rig_test->baseline(input_positions);
    auto tested = [&] {
      return m.rig_test->new_pairs(*carry_base, positions,
                                   m.faces_moved(m.rig.vertices, input_positions, positions));
    };
    std::vector<Vector3d> best = positions;
    auto best_left = left;
    std::size_t best_turned = m.turned_faces(motions, positions).size();
    int best_unfolded = 0;
    auto keep_if_best = [&] {
      const std::size_t turned = m.turned_faces(motions, positions).size();
      if (left.size() > best_left.size() || (left.size() == best_left.size() && turned >= best_turned))
        return;
      best = positions;
      best_left = left;
      best_turned = turned;
      best_unfolded = report.unfolded_faces;
    };
    for (int turn = 0; turn < 3; ++turn) {
      for (int round = 0; round < 4 && !left.empty(); ++round) {
        if (m.carried_count(left) < static_cast<int>(left.size())) break;
        if (m.carry_together(pose, options, left, input_positions, left.size(), *carry_base,
                             weights, positions) == 0)
          break;
        left = tested();
        keep_if_best();
      }
      std::size_t made = left.size() - static_cast<std::size_t>(m.carried_count(left));
      if (!m.turn_back(pose, options, input_positions, near, made, positions, report, true)) break;
      left = tested();
      keep_if_best();
    }
    positions = std::move(best);
    left = std::move(best_left);
    report.unfolded_faces = best_unfolded;
    report.timings_ms.emplace_back("carry", ms_since(t));
    if (left.size() >= input_pairs.size() && positions != input_positions) {
      positions = input_positions;  // no gain: the input kept, as the stages' end does
      left = input_pairs;
      report.unfolded_faces = 0;
      report.kept_input = true;
    }
    report.after = m.measure(m.detection(pose, positions), left.size());
    report.after.carried_from_rest = m.carried_count(left);
    for (std::size_t v = 0; v < positions.size(); ++v) {
      const double d = (positions[v] - input_positions[v]).norm();
      if (d <= 0) continue;
      ++report.moved_vertices;
      report.max_move = std::max(report.max_move, d);
    }
    report.carried_together = report.moved_vertices;
    std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(input_positions, positions);
    report.turned_near_contact =
        static_cast<int>(m.turned_near(motions, near, input_positions, positions));
    report.resolved = left.empty();
    report.fit_after = report.fit_before;
    report.timings_ms.emplace_back("total", ms_since(t0));
    return report;
  }

  // Stage 1: the pose, kept within the fit budget.
  const auto t1 = std::chrono::steady_clock::now();
  m.pose_stage(targets, options, pose, positions, report);
  // The pose the fit freed of the cut cylinders' contacts may make more pairs by the exact
  // test than it came with (the cylinders are the limb's outline, not its skin: the
  // armadillo's hip at 40° with its knee at 120°, 103 -> 153): then it is not kept, and the
  // surface resolves from the pose as it came.
  // (its baseline kept for the surface stage's tests, where a crease may be pressed)
  std::shared_ptr<const SelfIntersections::Baseline> posed_baseline;
  if (positions != input_positions) {
    if (crease_tried) posed_baseline = m.rig_test->baseline(positions);
    const std::size_t posed_pairs = posed_baseline
                                        ? m.rig_test->new_pairs(*posed_baseline, positions, {}).size()
                                        : m.rig_test->new_pairs(positions).size();
    if (posed_pairs > input_pairs.size()) {
      pose = input_pose;
      positions = input_positions;
      report.pose_blend = 0;
      report.silhouette_moved_px = 0;
      posed_baseline.reset();
    }
  }
  report.timings_ms.emplace_back("pose", ms_since(t1));

  // Stage 2: the surface. It moves vertices of the skinned mesh; where that stretches or
  // shrinks more than max_damaged_edges of the limb's edges to over twice or under half
  // their skinned length (the cuts crumpled at the inside of a knee), the skinned mesh of
  // stage 1 is kept instead: a contact left is reported, a torn skin would not be. Where
  // joints are bent sharply the creases are first pressed against their contact planes,
  // with rigid parts and with the skinned ones, with the limb pressed off the rest of the
  // mesh where it entered it and without; the one with the fewest pairs, if fewer than
  // before and with the skin whole, goes on to the pushes. Should that end with pairs left,
  // the pushes are tried without a crease too, and the one with fewer pairs kept.
  const std::vector<Vector3d> skinned = positions;
  const ResolveReport before_surface = report;
  // Whether the moves from `start` to `p` tear the skin (edges against the skinned mesh):
  // if so, `p` goes back to `start`.
  auto undone = [&](const std::vector<Vector3d>& start, std::vector<Vector3d>& p,
                    ResolveReport& r) {
    std::tie(r.limb_edges, r.damaged_edges) = m.damaged_edges(skinned, p);
    if (r.damaged_edges <= options.max_damaged_edges * r.limb_edges) return false;
    p = start;  // (the report keeps the damage that undid it)
    return true;
  };
  // The moves counted from the skinned mesh (creases included).
  auto count_moves = [&](const std::vector<Vector3d>& p, ResolveReport& r) {
    r.moved_vertices = 0;
    r.max_move = 0;
    for (std::size_t v = 0; v < p.size(); ++v) {
      const double d = (p[v] - skinned[v]).norm();
      if (d <= 0) continue;
      ++r.moved_vertices;
      r.max_move = std::max(r.max_move, d);
    }
  };
  // Each way of pressing moves a part of the limb from the skinned mesh: only the faces it
  // moved are tested again (and the pushes' test takes the pairs of the rig's faces from
  // there).
  const auto skinned_baseline =
      (skinned == input_positions || !crease_tried) ? input_baseline : posed_baseline;
  // The pushes from `p` (creased or skinned), undone back to it should they tear the skin.
  // Returns the pairs left.
  auto surface = [&](std::vector<Vector3d>& p, std::size_t pairs_now, ResolveReport& r) {
    std::size_t n = pairs_now;
    if (pairs_now > 0) {  // (a crease that took every pair leaves nothing to push)
      const std::vector<Vector3d> start = p;
      n = m.surface_stage(pose, options, p, r, skinned_baseline.get(), skinned);
      if (undone(start, p, r)) {
        r.surface_undone = true;
        n = pairs_now;
      }
    }
    count_moves(p, r);
    return n;
  };
  bool creased = false;
  const auto t2 = std::chrono::steady_clock::now();
  const auto skinned_pairs =
      skinned == input_positions ? input_pairs
      : skinned_baseline         ? m.rig_test->new_pairs(*skinned_baseline, skinned, {})
                                 : m.rig_test->new_pairs(skinned);
  std::size_t fewest = skinned_pairs.size();  // a crease must do better
  std::size_t fewest_turned = 0;               // with its fewest pairs
  const auto motions = bone_motions(m.rig, pose);
  // Faces turned over are turned back within two limb radii of the contact: the corners
  // of the new pairs, where the skinned mesh has them.
  const NearPoints near_contact = m.near_pairs(skinned_pairs, skinned);
  // The faces turned over at p with every corner there (where the skinned mesh has it).
  auto turned_near = [&](const std::vector<Vector3d>& p) {
    return m.turned_near(motions, near_contact, skinned, p);
  };
  // One way of pressing the crease, with its softness: kept if it leaves fewer pairs than
  // the best before, or as few with fewer faces turned over (`or_as_good`: or no more of
  // either). Returns whether it was kept.
  // (two names, not a binding: clang 14's lambdas cannot capture one)
  const std::pair<bool, bool> crease_takes =
      crease_tried ? m.crease_pairs(pose, options, skinned_pairs) : std::pair{false, false};
  const bool across = crease_takes.first, with_rest = crease_takes.second;
  auto press = [&](Impl::CreaseParts parts, bool off_the_rest, double softness,
                   bool or_as_good) {
    ResolveOptions pressing = options;
    pressing.crease_softness = softness;
    std::vector<Vector3d> p = skinned;
    ResolveReport r = before_surface;
    r.crease_vertices = m.crease_stage(pose, pressing, parts, across, off_the_rest, skinned_pairs, p);
    if (options.progress) ++*options.progress;
    if (r.crease_vertices == 0 || undone(skinned, p, r)) return false;
    // Faces the press or the skin turned over, turned back where that adds no pair.
    std::size_t left =
        m.rig_test->new_pairs(*skinned_baseline, p, m.faces_moved(m.rig.vertices, skinned, p)).size();
    if (m.turn_back(pose, options, skinned, near_contact, left, p, r))
      std::tie(r.limb_edges, r.damaged_edges) = m.damaged_edges(skinned, p);
    const std::size_t turned = turned_near(p);
    const bool better = left < fewest || (creased && left == fewest && turned < fewest_turned);
    const bool as_good = creased && left <= fewest && turned <= fewest_turned;
    if (!better && !(or_as_good && as_good)) return false;
    fewest = left;
    fewest_turned = turned;
    positions = std::move(p);
    report.crease_vertices = r.crease_vertices;
    report.crease_rigid = parts == Impl::CreaseParts::kRigid;
    report.crease_off_the_rest = off_the_rest;
    report.crease_softness = softness;
    report.limb_edges = r.limb_edges;
    report.damaged_edges = r.damaged_edges;
    report.unfolded_faces = r.unfolded_faces;
    creased = true;
    return true;
  };
  if (crease_tried) {
    // The four ways at crease_softness, until one leaves no pair and no face turned over.
    // Only those that can take a pair, and each once: where no pair lies across a bent
    // joint's contact plane, the planes are not pressed, so the parts pressed against them
    // do not matter (the skinned way would press as the rigid one did) and the ways without
    // the rest press nothing; where no pair is of the limb and the rest, the ways off the
    // rest press as those without it.
    for (int way = 0; way < kCreaseWays && !(creased && fewest == 0 && fewest_turned == 0); ++way) {
      if ((way % 2 && !across) || (way >= 2 && !(across && with_rest))) {
        if (options.progress) ++*options.progress;
        continue;
      }
      press(way % 2 ? Impl::CreaseParts::kSkinned : Impl::CreaseParts::kRigid, way < 2,
            options.crease_softness, false);
    }
    // Then the way kept, tighter (the skin that only touched the plane stops nearer to it:
    // a smaller gap), as long as that is as good.
    if (creased) {
      const auto parts =
          report.crease_rigid ? Impl::CreaseParts::kRigid : Impl::CreaseParts::kSkinned;
      const bool off_the_rest = report.crease_off_the_rest;
      for (const double tighter : kTighter)
        if (!press(parts, off_the_rest, tighter * options.crease_softness, true)) break;
    }
  }
  report.timings_ms.emplace_back("crease", ms_since(t2));
  // The contact is where the pairs were before the crease took them.
  if (creased) m.add_contact_vertices(skinned_pairs, report);
  // What the press left may be pleats of the skin alone (two faces a few rings apart, at
  // the side of a knee), which the pushes do not undo: smoothed first, and where that takes
  // every pair, the pushes do not run.
  bool pleats_first = false;
  if (options.surface && creased && fewest > 0) {
    const auto t = std::chrono::steady_clock::now();
    std::vector<Vector3d> p = positions;
    std::size_t n = fewest;
    bool smoothed = m.smooth_pleats(pose, options, skinned, near_contact, turned_near, n, p) && n == 0;
    if (!smoothed) {
      // (where the faces the press left turned over keep the pleats: both at once, the
      // faces turned back and the pleats that makes smoothed; the armadillo's knee at 130°
      // at 117k)
      p = positions;
      smoothed = m.unfold_and_smooth(pose, options, skinned, near_contact, turned_near, p) > 0;
    }
    if (smoothed) {
      positions = std::move(p);
      report.pleats_smoothed = pleats_first = true;
      count_moves(positions, report);
      std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(skinned, positions);
    }
    report.timings_ms.emplace_back("pleats_first", ms_since(t));
  }
  std::size_t pairs = pleats_first ? 0 : surface(positions, fewest, report);
  if (creased && pairs > 0) {
    const auto t_plain = std::chrono::steady_clock::now();
    std::vector<Vector3d> plain = skinned;
    ResolveReport plain_report = before_surface;
    plain_report.timings_ms = report.timings_ms;
    const std::size_t plain_pairs = surface(plain, skinned_pairs.size(), plain_report);
    if (plain_pairs < pairs) {
      positions = std::move(plain);
      report = std::move(plain_report);
      pairs = plain_pairs;
    }
    // (the whole try, kept or not: where it is kept, its pushes are also `surface`)
    report.timings_ms.emplace_back("surface_without_crease", ms_since(t_plain));
  }

  auto rest_still = [&] {
    for (int v : m.still)
      if (m.rig_slot[v] < 0 && positions[v] != skinned[v]) return false;
    return true;
  };
  // What the pushes turned over, or the skin did where no crease was pressed, turned back.
  const auto t3 = std::chrono::steady_clock::now();
  if (options.surface && m.turn_back(pose, options, skinned, near_contact, pairs, positions, report)) {
    count_moves(positions, report);
    std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(skinned, positions);
  }
  report.timings_ms.emplace_back("turn_back", ms_since(t3));

  // What turn_back left turned over, where turning it back folds the skin into pleats.
  const auto t_unfold = std::chrono::steady_clock::now();
  if (options.surface && pairs == 0 && rest_still()) {
    if (const std::size_t back =
            m.unfold_and_smooth(pose, options, skinned, near_contact, turned_near, positions)) {
      report.unfolded_faces += static_cast<int>(back);
      count_moves(positions, report);
      std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(skinned, positions);
    }
  }
  report.timings_ms.emplace_back("unfold_and_smooth", ms_since(t_unfold));

  // Pleats the skin was left with, smoothed out.
  const auto t4 = std::chrono::steady_clock::now();
  if (options.surface && pairs > 0 && m.smooth_pleats(pose, options, skinned, near_contact, turned_near,
                                                       pairs, positions)) {
    report.pleats_smoothed = true;
    count_moves(positions, report);
    std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(skinned, positions);
  }
  report.timings_ms.emplace_back("pleats", ms_since(t4));

  // The sides of the contact brought to meet (meet.h), where nothing is left to resolve.
  // Only the rig moves, judged by the rig's test: not where the pushes moved the rest of the
  // mesh (that test's still faces are where they were at rest).
  const auto t5 = std::chrono::steady_clock::now();
  std::size_t rig_left = 0;
  std::optional<std::vector<std::pair<int, int>>> rig_pairs;  // at `positions`, where tested
  if (options.surface && options.meet && pairs == 0 && rest_still()) {
    const std::vector<Vector3d> at = positions;
    rig_left = m.meet_sides(motions, input_positions, input_pairs, skinned, skinned_pairs,
                            positions, report);
    if (positions != at) {
      count_moves(positions, report);
      std::tie(report.limb_edges, report.damaged_edges) = m.damaged_edges(skinned, positions);
    }
    report.timings_ms.emplace_back("meet", ms_since(t5));
  } else {
    // (against the skinned state where there is one and only the rig moved since: by the
    // faces it moved; where the pushes moved the rest of the mesh, the whole test)
    rig_pairs = skinned_baseline && rest_still()
                    ? m.rig_test->new_pairs(*skinned_baseline, positions,
                                            m.faces_moved(m.rig.vertices, skinned, positions))
                    : m.rig_test->new_pairs(positions);
    rig_left = rig_pairs->size();
  }

  // What is left turned over near the contact (what the skin turned farther away, resolving
  // does not move).
  report.turned_near_contact = static_cast<int>(turned_near(positions));

  // Judged by the same test as `before`: the rig's faces against the whole mesh (and the
  // surface stage's, which also holds the faces of the rest of the mesh it pushed).
  const std::size_t left = std::max(rig_left, pairs);
  report.after = m.measure(m.detection(pose, positions), left);
  if (!m.rig_test->input_pairs().empty())
    report.after.carried_from_rest =
        m.carried_count(rig_pairs ? *rig_pairs : m.rig_test->new_pairs(positions));
  const std::size_t came_with = report.before.intersecting_face_pairs;
  auto changed = [&] {
    if (positions != input_positions) return true;
    for (std::size_t b = 0; b < pose.rotations.size(); ++b)
      if (pose.rotations[b].coeffs() != input_pose.rotations[b].coeffs()) return true;
    return false;
  };
  if (left > came_with || (left == came_with && changed())) {
    // More pairs than it came with (the pose stage can make a contact elsewhere), or as
    // many after moving something (no gain): the input is kept, as it was, and the report
    // says so (of the stages, only their times and how many contacts the pose had).
    pose = input_pose;
    positions = input_positions;
    const auto timings = std::move(report.timings_ms);
    const int contacts = report.contacts;
    report = at_start;
    report.timings_ms = timings;
    report.contacts = contacts;  // (whether another try of the pose may do better)
    report.after = report.before;
    report.kept_input = true;
  }
  report.resolved = report.after.intersecting_face_pairs == 0;
  for (const auto& t : targets) report.fit_after.push_back(measure_fit(m.rig, pose, t));
  for (std::size_t v = 0; v < targets.size(); ++v)
    report.fit_loss_px =
        std::max(report.fit_loss_px, report.fit_after[v].rms_px - report.fit_before[v].rms_px);
  report.timings_ms.emplace_back("total", ms_since(t0));
  return report;
}

}  // namespace sketchbone::deform
