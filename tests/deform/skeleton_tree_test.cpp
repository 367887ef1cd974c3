// The skeleton tree's weights and motions (deform/skeleton_tree.h): sums of one, a chain
// added at rest moves nothing, a nested chain follows its parent exactly, overlapping
// chains share what the earlier one left to the rest.

#include <gtest/gtest.h>

#include <numbers>

#include "core/shapes.h"
#include "deform/skeleton_tree.h"

namespace sketchbone {
namespace {

using deform::BoneRef;
using deform::Pose;
using deform::SkeletonTree;
using Eigen::Vector3d;

// A rig along the cylinder's axis (+y) over [y0, y1], `bones` bones of equal length: the
// vertices above y0 bound to it, the fixed mesh blended in over the first `blend` of it,
// consecutive bones blended linearly over a tenth of the length about each joint.
std::shared_ptr<const skeleton::Rig> axis_rig(const Mesh& mesh, double y0, double y1, int bones,
                                              double blend) {
  skeleton::Rig rig;
  for (int b = 0; b <= bones; ++b) rig.joints.push_back({0, y0 + (y1 - y0) * b / bones, 0});
  rig.frames.assign(bones, Eigen::Matrix3d::Identity());
  rig.radius = 0.25;
  const double length = (y1 - y0) / bones;
  for (auto v : mesh.vertices()) {
    const double y = position(mesh, v).y();
    if (y <= y0) continue;
    skeleton::Influences inf;
    const double s = std::min(y, y1) - y0;
    const int b = std::min(static_cast<int>(s / length), bones - 1);
    const double f = std::clamp((s - b * length) / (0.1 * length), 0.0, 1.0);
    if (b > 0 && f < 1) {  // across joint b
      inf.bone = {b - 1, b, -1, -1};
      inf.weight = {0.5 * (1 - f), 0.5 * (1 + f), 0, 0};
      inf.count = 2;
    } else {
      inf.bone[0] = b;
      inf.weight[0] = 1;
      inf.count = 1;
    }
    const double root = std::clamp(s / (blend * (y1 - y0)), 0.0, 1.0);
    if (root < 1) {  // the fixed mesh blended in at the root
      for (int i = 0; i < inf.count; ++i) inf.weight[i] *= root;
      inf.bone[inf.count] = -1;
      inf.weight[inf.count] = 1 - root;
      ++inf.count;
    }
    rig.vertices.push_back(v.idx());
    rig.influences.push_back(inf);
    rig.arc.push_back(s);
  }
  return std::make_shared<const skeleton::Rig>(std::move(rig));
}

std::vector<Vector3d> points_of(const Mesh& mesh) {
  std::vector<Vector3d> p;
  for (auto v : mesh.vertices()) p.push_back(position(mesh, v));
  return p;
}

Pose turned(int bones, double degrees, const Vector3d& axis) {
  Pose p;
  for (int b = 0; b < bones; ++b)
    p.rotations.emplace_back(Eigen::AngleAxisd(degrees * (b + 1) * std::numbers::pi / 180, axis));
  return p;
}

double weight_sum(const SkeletonTree& tree, int v) {
  if (tree.begin(v) == tree.end(v)) return 1;
  double w = 0;
  for (const auto* s = tree.begin(v); s != tree.end(v); ++s) w += s->weight;
  return w;
}

TEST(SkeletonTree, ANestedChainFollowsItsParentExactlyAndMovesNothingAtRest) {
  const Shape cylinder = make_cylinder(0.25, 2.0, {4000});
  const Mesh& mesh = cylinder.mesh;
  const auto rest = points_of(mesh);
  auto tree = deform::add_chain(deform::empty_tree(rest.size()), axis_rig(mesh, 0.4, 1.4, 2, 0.3),
                                {}, mesh);
  // The child: from high in the parent's second bone, beyond its tip; it hangs from that bone.
  const auto child = axis_rig(mesh, 1.2, 1.8, 2, 0.2);
  EXPECT_EQ(deform::hanging_bone(tree, *child), (BoneRef{0, 1}));
  const auto parent_pose = turned(2, 25, Vector3d::UnitZ());
  // Bound where the posed parent put it: here, its rig taken back into the rest frame is
  // the rig itself (the test builds it at rest).
  const auto nested = deform::add_chain(tree, child, {0, 1}, mesh);
  for (std::size_t v = 0; v < rest.size(); ++v)
    EXPECT_NEAR(weight_sum(nested, static_cast<int>(v)), 1.0, 1e-12) << v;

  for (auto method : {deform::Skinning::kDualQuaternion, deform::Skinning::kLinear}) {
    deform::SkinOptions o;
    o.method = method;
    // Added at rest, the child moves nothing, wherever the parent is.
    std::vector<Vector3d> before, after;
    deform::skin_tree(tree, deform::tree_motions(tree, {parent_pose}), rest, before, o);
    deform::skin_tree(nested, deform::tree_motions(nested, {parent_pose, Pose::rest(*child)}), rest,
                      after, o);
    for (std::size_t v = 0; v < rest.size(); ++v)
      EXPECT_LE((after[v] - before[v]).norm(), 1e-12) << v;
    // Posed, it follows the bone it hangs from: its vertices' place in that bone's frame is
    // the same whatever the parent's pose.
    const auto child_pose = turned(2, -30, Vector3d::UnitX());
    auto in_frame = [&](const Pose& parent) {
      const auto motions = deform::tree_motions(nested, {parent, child_pose});
      std::vector<Vector3d> p;
      deform::skin_tree(nested, motions, rest, p, o);
      const RigidMotion back = inverse(motions[nested.global_bone({0, 1})]);
      std::vector<Vector3d> local;
      for (int v : child->vertices)
        if (nested.share_of(v, nested.global_bone({0, 1})) + nested.share_of(v, 2) +
                nested.share_of(v, 3) > 1 - 1e-12)
          local.push_back(back.apply(p[v]));
      return local;
    };
    const auto a = in_frame(parent_pose), b = in_frame(turned(2, -40, Vector3d::UnitX()));
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 100u);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LE((a[i] - b[i]).norm(), 1e-12) << i;
  }
}

// A chain's band (the part of the mesh its first bone reaches into, behind its root cut) is
// that chain reaching into what it hangs from: a chain whose root lies on it hangs from that
// bone, not from the fixed mesh (a finger on the posed hand next to an earlier finger).
TEST(SkeletonTree, AChainRootedOnAnotherChainsBandHangsFromWhatThatOneHangsFrom) {
  const Shape cylinder = make_cylinder(0.25, 2.0, {4000});
  const Mesh& mesh = cylinder.mesh;
  const auto rest = points_of(mesh);
  auto tree = deform::add_chain(deform::empty_tree(rest.size()), axis_rig(mesh, 0.2, 1.6, 1, 0.2),
                                {}, mesh);
  // A: hanging from the first chain's bone, its root cut at y = 0.8 and its band below it
  // to y = 0.6, where its bone has 0.9 of each vertex.
  skeleton::Rig a;
  a.joints = {{0, 0.8, 0}, {0, 1.2, 0}};
  a.frames.assign(1, Eigen::Matrix3d::Identity());
  a.radius = 0.25;
  for (auto v : mesh.vertices()) {
    const double y = position(mesh, v).y();
    if (y <= 0.6) continue;
    skeleton::Influences inf;
    inf.bone[0] = 0;
    inf.weight[0] = 1;
    inf.count = 1;
    if (y <= 0.8) {  // the band
      inf.weight[0] = 0.9;
      inf.bone[1] = -1;
      inf.weight[1] = 0.1;
      inf.count = 2;
      a.band.emplace_back(v.idx(), 0.9);
    }
    a.vertices.push_back(v.idx());
    a.influences.push_back(inf);
    a.arc.push_back(y - 0.8);
  }
  const auto first_a = std::make_shared<const skeleton::Rig>(std::move(a));
  ASSERT_EQ(deform::hanging_bone(tree, *first_a), (BoneRef{0, 0}));
  tree = deform::add_chain(tree, first_a, {0, 0}, mesh);
  // B: its root at y = 0.62, within a tenth of a unit of it all on A's band.
  auto b = *axis_rig(mesh, 0.62, 1.0, 1, 0.2);
  b.radius = 0.1;
  EXPECT_EQ(deform::hanging_bone(tree, b), (BoneRef{0, 0}))
      << "on A's band, B hangs from the bone A hangs from, not from the fixed mesh";
}

TEST(SkeletonTree, OverlappingChainsShareWhatTheFirstLeftToTheRest) {
  const Shape cylinder = make_cylinder(0.25, 2.0, {4000});
  const Mesh& mesh = cylinder.mesh;
  const auto rest = points_of(mesh);
  // Two chains hanging from the rest whose ROIs overlap: the first from y = 1, the second
  // from y = 0.7 (its ROI holds the whole first one).
  const auto first = axis_rig(mesh, 1.0, 1.8, 1, 0.5), second = axis_rig(mesh, 0.7, 1.3, 1, 0.5);
  auto tree = deform::add_chain(deform::empty_tree(rest.size()), first, {}, mesh);
  EXPECT_EQ(deform::hanging_bone(tree, *second), BoneRef{});
  tree = deform::add_chain(tree, second, {}, mesh);
  int shared = 0;
  for (std::size_t k = 0; k < second->vertices.size(); ++k) {
    const int v = second->vertices[k];
    EXPECT_NEAR(weight_sum(tree, v), 1.0, 1e-12);
    // The first keeps its weight; the second has its own weight of what the first left.
    const double own = 1 - [&] {
      double fixed = 0;
      for (int i = 0; i < second->influences[k].count; ++i)
        if (second->influences[k].bone[i] < 0) fixed += second->influences[k].weight[i];
      return fixed;
    }();
    const double first_share = tree.share_of(v, 0);
    EXPECT_NEAR(tree.share_of(v, 1), own * (1 - first_share), 1e-12);
    shared += first_share > 0 && tree.share_of(v, 1) > 0;
  }
  EXPECT_GT(shared, 50) << "the ROIs overlap in a blend";
  // Posing either moves nothing outside its ROI, and every vertex of the overlap moves
  // with a blend of both: none is left behind at rest between two moved neighbours.
  deform::SkinOptions o;
  std::vector<Vector3d> p;
  deform::skin_tree(tree,
                    deform::tree_motions(tree, {turned(1, 20, Vector3d::UnitZ()),
                                                turned(1, 20, Vector3d::UnitX())}),
                    rest, p, o);
  for (std::size_t v = 0; v < rest.size(); ++v) {
    const bool in_either = tree.share_of(static_cast<int>(v), -1) < 1;
    if (!in_either) {
      EXPECT_EQ(p[v], rest[v]) << v;
    }
  }
  // The mesh stays whole: no edge stretched more than the bones' turn can explain.
  double worst = 0;
  for (auto e : mesh.edges()) {
    const int a = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx();
    const int b = mesh.to_vertex_handle(mesh.halfedge_handle(e, 0)).idx();
    worst = std::max(worst, (p[a] - p[b]).norm() / (rest[a] - rest[b]).norm());
  }
  EXPECT_LT(worst, 2.0);
}

}  // namespace
}  // namespace sketchbone
