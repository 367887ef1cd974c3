#pragma once
// The exact self-intersection test of a (posed) mesh: candidate face pairs from Embree's BVH
// collision of the faces' bounding boxes, then an exact triangle-triangle test (Guigue and
// Devillers' test on exact orientation predicates, core/predicates.h: coplanar triangles by
// their edges and corners, triangles without area by their edges). Faces that share a
// vertex are neighbours, not intersections, and are skipped.

#include <array>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/bvh.h"
#include "core/mesh.h"

namespace sketchbone::deform {

/// Whether two triangles share a point (closed triangles: touching counts), decided
/// exactly for the given doubles.
bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                         const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

/// Whether two faces of a mesh (their corners, the vertices at `positions`) intersect:
/// faces that share a corner are neighbours, never an intersection.
bool faces_intersect(const std::array<int, 3>& x, const std::array<int, 3>& y,
                     const std::vector<Eigen::Vector3d>& positions);

/// Every pair of faces (f < g, sharing no vertex) whose triangles intersect, with the
/// vertices at `positions` (indexed by vertex; the mesh's own points when empty), sorted.
/// The BVHs are built on `device` (the mesh index's). Throws std::bad_alloc when Embree
/// runs out of memory.
std::vector<std::pair<int, int>> intersecting_face_pairs(
    const BvhDevice& device, const Mesh& mesh,
    const std::vector<Eigen::Vector3d>& positions = {});

/// The test after each pose of a rig: only faces with a moving corner can make new pairs,
/// so the BVH of the others is built once, at rest, with the input's own pairs.
class SelfIntersections {
 public:
  SelfIntersections(const BvhDevice& device, const Mesh& mesh, std::vector<int> moving_faces);
  /// The same, with the input's pairs of `known`'s moving faces taken from it (`known` is of
  /// the same mesh): only the other moving faces are tested at rest, against the faces
  /// that are not `known`'s.
  SelfIntersections(const BvhDevice& device, const Mesh& mesh, std::vector<int> moving_faces,
                    const SelfIntersections& known);
  ~SelfIntersections();
  SelfIntersections(const SelfIntersections&) = delete;
  SelfIntersections& operator=(const SelfIntersections&) = delete;

  /// Intersecting pairs (sorted) with a moving face, the vertices at `positions`.
  std::vector<std::pair<int, int>> pairs(const std::vector<Eigen::Vector3d>& positions) const;
  /// Those of them the input mesh did not already have.
  std::vector<std::pair<int, int>> new_pairs(const std::vector<Eigen::Vector3d>& positions) const;
  /// The input's own pairs with a moving face.
  const std::vector<std::pair<int, int>>& input_pairs() const;

  /// A state of the moving faces (their BVH and pairs at some positions) against which a
  /// later state that moves only a few of them is tested by those few alone.
  struct Baseline;
  std::shared_ptr<const Baseline> baseline(const std::vector<Eigen::Vector3d>& positions) const;
  /// The same at `positions`, its pairs taken from `known`'s baseline `from` (`known` is of
  /// the same mesh, its moving faces among these): `positions` differ from `from`'s only at
  /// corners of `touched` (sorted faces moving in `known`), and every vertex that is no
  /// corner of `known`'s moving faces is at the mesh's own point in both. Its pairs are
  /// `known`'s there and the input's of two other faces; only trees are built (for the
  /// other faces, and the touched ones).
  std::shared_ptr<const Baseline> baseline(const std::vector<Eigen::Vector3d>& positions,
                                           const SelfIntersections& known, const Baseline& from,
                                           const std::vector<int>& touched) const;
  /// new_pairs(positions), where `positions` differ from the baseline's only at corners of
  /// `touched` (sorted moving faces; the others' corners are where the baseline has them).
  std::vector<std::pair<int, int>> new_pairs(const Baseline& baseline,
                                             const std::vector<Eigen::Vector3d>& positions,
                                             const std::vector<int>& touched) const;

 private:
  // Every pair with a moving face at `positions` (sorted), as new_pairs(baseline, ...)
  // finds them, the input's own kept.
  std::vector<std::pair<int, int>> all_pairs(const Baseline& baseline,
                                             const std::vector<Eigen::Vector3d>& positions,
                                             const std::vector<int>& touched) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The pairs of `now` that are not in `before` (both sorted).
std::vector<std::pair<int, int>> new_pairs(const std::vector<std::pair<int, int>>& before,
                                           const std::vector<std::pair<int, int>>& now);

/// The rings of faces (faces that share a corner) within which a new pair still counts as
/// an input pair carried along (CarriedFromInput).
inline constexpr int kCarriedRings = 3;

/// Which new pairs are the input's own intersections carried along: a mesh that
/// intersects itself at rest (two sheets crossing at a crotch), moved by a pose that is not
/// rigid there, has its line of intersection slide onto neighbouring faces, which makes
/// face pairs new to the input where no new contact is. A pair counts as carried when each
/// of its faces is within `rings` rings of one face of an input pair, its other face within
/// `rings` of that pair's other face. Built once for a mesh's input pairs (the faces near
/// each of them indexed), then asked of any pairs.
class CarriedFromInput {
 public:
  CarriedFromInput(const Mesh& mesh, const std::vector<std::pair<int, int>>& input_pairs,
                   int rings = kCarriedRings);
  /// Per pair of `pairs` (new to the input), whether it is carried.
  std::vector<char> operator()(const std::vector<std::pair<int, int>>& pairs) const;
  /// How many of `pairs` are.
  int count(const std::vector<std::pair<int, int>>& pairs) const;

 private:
  // Per face near an input pair: (the pair, which of its faces it is near).
  std::unordered_map<int, std::vector<std::pair<int, int>>> near_;
};

}  // namespace sketchbone::deform
