#pragma once
// Joints of the deformation skeleton along the selection's skeleton (cut centres): the
// root at the end cut attached to the larger rest of the mesh, inner joints evenly spaced
// and moved to nearby narrowings of the cut area (knees, knuckles) or, failing one, to a
// nearby bend of the skeleton. How many, when not asked for, follows the limb's length
// over its thickness and its narrowings and bends.

#include <vector>

#include "selection/selection.h"

namespace sketchbone::skeleton {

struct JointOptions {
  int bones = 0;  // bones between root and tip; 0: automatic (one per
                  // diameters_per_bone mean diameters, at least two for a
                  // limb longer than 2.5 diameters, and one more than its
                  // narrowings and bends; at most max_auto_bones)
  double diameters_per_bone = 2;
  double two_bones_from = 1.5;  // diameters of length from which automatic gives two bones
  int max_auto_bones = 8;
  double feature_bend_deg = 25;   // a bend the automatic count gives a joint
  double narrowing_window = 0.3;  // an inner joint may move this fraction of a bone's length
                                  // toward a local minimum of the cut area (a knee) or,
                                  // where there is none, to the sharpest bend
  double min_bend_deg = 15;       // a bend counts when the skeleton turns this much within
                                  // about a limb radius; 0: bends are not looked for
};

struct Joints {
  std::vector<Eigen::Vector3d> positions;  // root first
  std::vector<double> skeleton_param;      // position along the skeleton polyline, as a
                                           // fractional index in the selection's order
};

/// The joints for a selection. @return joints (at least two), root first
Joints place_joints(const selection::Selection& selection, const JointOptions& options = {});

/// Room to bend: each bone's length against the limb's radius at its ends (the larger cut
/// radius at its two joints). A bone shorter than the limb is thick folds the skin on the
/// inside of a bend at its joints (the armadillo's shin in three bones: 76 faces turned
/// over at a 100° arc).
struct BoneRoom {
  double ratio = 0;    // the smallest length over radius, bone `bone`
  int bone = 0;
  int most_bones = 1;  // the most bones, evenly spaced, each at least the limb's largest
                       // radius long
};
BoneRoom bone_room(const selection::Selection& selection, const Joints& joints);

}  // namespace sketchbone::skeleton
