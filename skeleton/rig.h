#pragma once
// The rig of a selection: a chain of bones through its joints, root first, and every moved
// vertex bound to the bones. The binding comes from the cut cylinders (the ROI as the
// generalised cylinder of its ordered cuts): a vertex's place between consecutive cuts
// gives its arc length along the skeleton, and that gives its bones — one inside a bone,
// two blended smoothly across a joint, the fixed mesh blended in at the root cut. The part
// of the mesh beyond the tip cut (a foot, a fingertip) moves rigidly with the last bone.

#include <array>
#include <utility>
#include <vector>

#include "selection/selection.h"
#include "skeleton/joints.h"

namespace sketchbone::skeleton {

/// Up to four influences of one vertex; bone -1 is the fixed rest of the mesh.
struct Influences {
  std::array<int, 4> bone{-1, -1, -1, -1};
  std::array<double, 4> weight{0, 0, 0, 0};  // sum to 1
  int count = 0;
};

struct BindOptions {
  double joint_blend = 0.3;  // across a joint the two bones blend over this fraction of the
                             // shorter one on either side (at least the limb's radius, at
                             // most 45% of the shorter bone: a bend needs room on its inside)
  double root_blend = 0.4;   // from the root cut the fixed mesh blends into the first bone
                             // over this fraction of the first bone (at least two radii, at
                             // most 90% of the bone)
  double root_band = 3;      // > 0: the first bone also reaches this far beyond the root cut
                             // into the rest of the mesh, in root-cut radii (at least so
                             // far that the whole blend spans four): a bend at the root is
                             // spread over both sides of it, as a joint's is. 0: the rest
                             // of the mesh stays still
};

struct Rig {
  std::vector<Eigen::Vector3d> joints;     // rest positions, root first; bone b joins
                                           // joints[b] and joints[b + 1]
  std::vector<Eigen::Matrix3d> frames;     // per bone: columns (along the bone, u, v),
                                           // transported without twist from bone to bone
  std::vector<int> vertices;               // the vertices the rig moves, ascending
  std::vector<Influences> influences;      // per moved vertex
  std::vector<double> arc;                 // per moved vertex: arc length from the root
                                           // along the bones (beyond the tip: the tip's;
                                           // beyond the root: its distance, negative)
  std::size_t beyond_tip = 0;              // moved vertices beyond the tip cut
  std::vector<int> tip_vertices;           // those vertices, ascending
  bool held_beyond_tip = false;            // the mesh beyond the tip cut joins the rest of
                                           // the mesh elsewhere (a loop): it stays put
  std::vector<std::pair<int, double>> band;  // moved vertices beyond the root cut (the rest
                                             // of the mesh the first bone reaches into),
                                             // ascending, with the first bone's weight
                                             // (also in `vertices`)
  double root_band_width = 0;              // how far beyond the root cut it reaches
  std::vector<int> faces;                  // faces with a moved corner, ascending
  selection::Plane root_plane, tip_plane;  // the end cuts' planes, normals toward the tip
  std::vector<double> joint_arc;           // per joint: arc length from the root
  double radius = 0;                       // mean cut radius (circumference / 2 pi)
  std::vector<double> cut_arc;             // per cut, root first: arc length from the root
  BindOptions options;                     // what the weights were made with

  int bones() const { return static_cast<int>(joints.size()) - 1; }
};

/// How far from the root cut into the first bone the fixed mesh blends in (past the band
/// behind the cut, which starts it).
double root_blend_width(const Rig& rig);

/// The influences at arc length s from the root (what a vertex there is bound to).
Influences influences_at(const Rig& rig, double s);

/// Binds the mesh to the selection's joints.
/// @return the rig, or Error{no_selection} for a selection without cuts or joints
Result<Rig> bind(const Mesh& mesh, const selection::Selection& selection, const Joints& joints,
                 const BindOptions& options = {});

/// The rig moved rigidly (joints, frames, end planes; its vertices and weights the same).
Rig moved_by(const Rig& rig, const RigidMotion& m);

}  // namespace sketchbone::skeleton
