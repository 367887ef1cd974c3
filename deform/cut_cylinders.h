#pragma once
// The ROI as the generalised cylinder of its ordered cuts (seed §6): rings, root first,
// each the cut's polygon, centre and mean radius. After a pose each ring moves with the
// skinning at its arc length, so the posed cylinder is known without touching the mesh;
// each segment between consecutive rings has a bounding box for a fast first pass.
// Detection: vertices of the rest of the mesh inside a posed segment (with their depth
// and the way out), and segments far apart along the limb that overlap (the limb folding
// onto itself).

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "deform/skinning.h"
#include "selection/selection.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

struct CutRing {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;  // mean distance of the polygon to the centre
  double arc = 0;     // arc length from the root ring along the rest skeleton
  std::vector<Eigen::Vector3d> polygon;
};

struct CutCylinder {
  std::vector<CutRing> rings;               // root first
  std::vector<Eigen::AlignedBox3d> bounds;  // per segment (rings i, i + 1)
};

/// The selection's cuts as rings, root first.
CutCylinder rest_cylinder(const selection::Selection& selection);

/// `rest` with the part of the mesh beyond its last ring (`beyond`, at rest: a hand past
/// the wrist, a foot past the ankle) as one more segment: the last ring carried along
/// `toward` (unit, to the tip) as far as the farthest of those points goes. `rest` itself
/// where they do not reach past the last ring by a quarter of its radius.
CutCylinder with_tip_segment(const CutCylinder& rest, const std::vector<Eigen::Vector3d>& beyond,
                             const Eigen::Vector3d& toward);

/// The rings moved by the pose (dual-quaternion blend of the bones at each ring's arc).
CutCylinder posed_cylinder(const skeleton::Rig& rig, const CutCylinder& rest, const Pose& pose);

struct Penetration {
  int vertex = -1;
  int segment = -1;
  double depth = 0;                                   // how far inside the segment's surface
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();  // radial, unit: the way out
};

struct Detection {
  std::vector<Penetration> penetrating;    // vertices of the rest inside the limb
  std::vector<std::pair<int, int>> folds;  // overlapping segments, i < j - 2
  double max_depth = 0;
};

/// Finds where the posed limb enters the rest of the mesh and itself. `still` says which
/// vertices the rig does not move (only those can be entered); positions are theirs.
/// `least_depth` (per segment, world units; none when empty): a vertex counts as inside a
/// segment only from that depth (a part that is no cylinder, only where deep in it).
Detection detect(const CutCylinder& posed, const std::vector<Eigen::Vector3d>& positions,
                 const std::vector<int>& still, const std::vector<double>& least_depth = {});

}  // namespace sketchbone::deform
