#pragma once
// One skeleton for a whole character: the chains of the session's selections, each a rig
// bound in the rest mesh's frame and hanging from a bone of an earlier chain or from the
// fixed rest of the mesh, and every vertex's weights over all their bones together.
//
// A chain's bones move with the bone it hangs from: bone i of chain c moves by
// M_parent ∘ L_i, its own pose's motion L_i (deform/skinning.h) composed with the parent
// bone's whole motion, as an armature's child bones do. A new chain takes over, on each of
// its vertices, the share of the bone it hangs from (the share of the fixed mesh for a
// chain that hangs from the rest): that share p is split as the chain's own binding
// splits a whole vertex (p × its fixed weight stays with the parent bone, p × w_i goes to
// its bone i), and every other share is kept. So weights still sum to one, a chain made at
// rest moves nothing (its bones start where the parent bone is), a nested chain follows its
// parent, and where two chains hanging from the rest overlap (a shoulder and a neck) the
// later one moves only what the earlier one left to the rest, blending smoothly into it.
// A rig's band beyond its root cut (skeleton::BindOptions::root_band) is shared the same
// way: where the bands of two limbs overlap (two legs at the hip) or a band reaches into
// another limb, the later chain moves what the earlier left, so there the order counts.

#include <memory>
#include <vector>

#include "deform/skinning.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

/// A bone of the tree: chain and bone within it; chain -1 is the fixed rest of the mesh.
struct BoneRef {
  int chain = -1;
  int bone = -1;
  friend bool operator==(const BoneRef&, const BoneRef&) = default;
};

/// One vertex's share of one bone (global bone index, -1 for the fixed mesh).
struct Share {
  int bone = -1;
  double weight = 0;
};

struct SkeletonTree {
  struct Chain {
    std::shared_ptr<const skeleton::Rig> rig;  // in the rest mesh's frame
    BoneRef parent;                            // chain -1: hangs from the rest
  };
  std::vector<Chain> chains;     // parents before children
  std::vector<int> first_bone;   // per chain: the global index of its bone 0
  std::vector<int> offsets{0};   // per vertex v: its shares are [offsets[v], offsets[v + 1])
  std::vector<Share> shares;     // a vertex without any is wholly the fixed mesh's
  std::vector<int> moved;        // the vertices with a share of a bone, ascending
  std::vector<int> faces;        // the faces with a corner in `moved`, ascending

  int bones() const;
  int global_bone(const BoneRef& b) const { return b.chain < 0 ? -1 : first_bone[b.chain] + b.bone; }
  BoneRef bone_ref(int global) const;
  const Share* begin(int v) const { return shares.data() + offsets[v]; }
  const Share* end(int v) const { return shares.data() + offsets[v + 1]; }
  /// The share of global bone g (-1: the fixed mesh) in vertex v's weights.
  double share_of(int v, int g) const;
  /// True when chain `c` is `ancestor` or hangs from it through other chains.
  bool descends_from(int c, int ancestor) const;
};

/// The tree of a mesh of `vertices` vertices with no chain (every vertex fixed).
SkeletonTree empty_tree(std::size_t vertices);

/// The tree with one more chain, bound by `rig` (its vertices, influences: bone -1 is the
/// fixed mesh), hanging from `parent`; see the top of this file for how it shares weights.
SkeletonTree add_chain(const SkeletonTree& tree, std::shared_ptr<const skeleton::Rig> rig,
                       BoneRef parent, const Mesh& mesh);

/// The bone that carries most of the weight where `rig`'s limb starts (its vertices within
/// a radius of the root cut, on the limb's side): the bone a chain bound by it hangs from.
/// A chain's share on the band behind its root cut counts as the share of the bone that
/// chain hangs from (the fixed mesh's for one on the rest).
BoneRef hanging_bone(const SkeletonTree& tree, const skeleton::Rig& rig);

/// Of `among`, the vertices with a share of a bone that moves with chain c (its own, and
/// those of the chains hanging from it however deep), in the same order.
std::vector<int> moving_with(const SkeletonTree& tree, int c, const std::vector<int>& among);

/// Every bone's whole motion (global index), from each chain's own pose.
std::vector<RigidMotion> tree_motions(const SkeletonTree& tree, const std::vector<Pose>& poses);

/// The motion of `bone` (the identity for the fixed mesh) among tree_motions' results.
RigidMotion motion_of(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
                      BoneRef bone);

/// Writes the skinned positions of the tree's moved vertices into `positions` (indexed by
/// vertex; every other vertex gets its rest position), from the rest positions.
void skin_tree(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
               const std::vector<Eigen::Vector3d>& rest, std::vector<Eigen::Vector3d>& positions,
               const SkinOptions& options = {});
/// The same for the given vertices only (`positions` holds every vertex already).
void skin_vertices(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
                   const std::vector<Eigen::Vector3d>& rest, const std::vector<int>& vertices,
                   std::vector<Eigen::Vector3d>& positions, const SkinOptions& options = {});

}  // namespace sketchbone::deform
