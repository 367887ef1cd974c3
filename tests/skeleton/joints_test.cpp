#include "skeleton/joints.h"

#include <Eigen/Geometry>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

// A straight synthetic selection along +y, n cuts of circumference 1, with one narrowing.
selection::Selection straight(int n, double length, int narrow_at = -1) {
  selection::Selection sel;
  for (int i = 0; i < n; ++i) {
    sel.skeleton.push_back(Vector3d(0, length * i / (n - 1), 0));
    selection::Cut c;
    c.circumference = 1.0;
    c.area = i == narrow_at ? 0.04 : 0.08;
    sel.cuts.push_back(c);
  }
  return sel;
}

TEST(Joints, EvenlySpacedRootFirst) {
  auto sel = straight(41, 4.0);
  skeleton::JointOptions opt;
  opt.bones = 4;
  opt.narrowing_window = 0;
  const auto j = skeleton::place_joints(sel, opt);
  ASSERT_EQ(j.positions.size(), 5u);
  for (int k = 0; k <= 4; ++k) EXPECT_NEAR((j.positions[k] - Vector3d(0, k, 0)).norm(), 0, 1e-12);
  sel.root_at_first = false;
  const auto r = skeleton::place_joints(sel, opt);
  EXPECT_NEAR((r.positions.front() - Vector3d(0, 4, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(r.skeleton_param.front(), 40, 1e-9);
  EXPECT_NEAR(r.skeleton_param.back(), 0, 1e-9);
}

// Radius 1/(2 pi) = 0.159 on a limb 1 long: eight bones are 0.79 radii long each (too
// short to bend without folding), four are 1.57; the most that keep a radius is six.
TEST(Joints, BoneRoomSaysWhenBonesAreShorterThanTheLimbIsThick) {
  const auto sel = straight(61, 1.0);
  skeleton::JointOptions opt;
  opt.narrowing_window = 0;
  opt.bones = 8;
  const auto tight = skeleton::bone_room(sel, skeleton::place_joints(sel, opt));
  EXPECT_NEAR(tight.ratio, 0.125 * 2 * std::numbers::pi, 1e-9);
  EXPECT_EQ(tight.most_bones, 6);
  opt.bones = 4;
  EXPECT_NEAR(skeleton::bone_room(sel, skeleton::place_joints(sel, opt)).ratio,
              0.25 * 2 * std::numbers::pi, 1e-9);
  opt.bones = 6;
  EXPECT_GE(skeleton::bone_room(sel, skeleton::place_joints(sel, opt)).ratio, 1.0);
}

TEST(Joints, AutomaticCountFollowsTheLimbsProportions) {
  // Diameter 1/pi: one bone per two diameters, two at least beyond 1.5 diameters.
  const double diameter = 1.0 / std::numbers::pi;
  for (auto [length, expected] : {std::pair{0.3, 1}, std::pair{0.45, 1}, std::pair{0.5, 2},
                                  std::pair{1.0, 2}, std::pair{3.0, 5}, std::pair{8.0, 8}}) {
    const auto j = skeleton::place_joints(straight(61, length));
    EXPECT_EQ(j.positions.size(), static_cast<std::size_t>(expected + 1))
        << length << " long, " << length / diameter << " diameters";
  }
}

// A limb of 4.7 diameters (two bones by its length) with two knees gets a bone more than
// its knees, and the inner joints sit on them; so does one with two bends.
TEST(Joints, AutomaticCountGivesEveryKneeAndBendAJoint) {
  auto knees = straight(61, 1.5);
  for (int i : {18, 38}) knees.cuts[i].area = 0.05;  // y = 0.45 and 0.95
  const auto j = skeleton::place_joints(knees);
  ASSERT_EQ(j.positions.size(), 4u);
  EXPECT_NEAR(j.positions[1].y(), 0.45, 1e-9);
  EXPECT_NEAR(j.positions[2].y(), 0.95, 1e-9);
  // A shallow narrowing (10%) is no knee.
  auto shallow = straight(61, 1.5);
  for (int i : {18, 38}) shallow.cuts[i].area = 0.072;
  EXPECT_EQ(skeleton::place_joints(shallow).positions.size(), 3u);
  // Two bends of 40 degrees, at arc length 0.5 and 1.0 (no narrowing).
  auto bent = straight(61, 1.5);
  const double turn = 40 * std::numbers::pi / 180;
  Vector3d dir(0, 1, 0), at(0, 0, 0);
  for (int i = 1; i < 61; ++i) {
    const double s = 1.5 * i / 60;
    if (std::abs(s - 0.5) < 1e-9 || std::abs(s - 1.0) < 1e-9)
      dir = Eigen::AngleAxisd(turn, Vector3d::UnitZ()) * dir;
    at += (1.5 / 60) * dir;
    bent.skeleton[i] = at;
  }
  EXPECT_EQ(skeleton::place_joints(bent).positions.size(), 4u);
}

TEST(Joints, InnerJointsMoveToANearbyNarrowing) {
  // A knee at index 22 of 41 (y = 2.2), near the middle joint at y = 2.
  auto sel = straight(41, 4.0, 22);
  skeleton::JointOptions opt;
  opt.bones = 2;
  const auto j = skeleton::place_joints(sel, opt);
  ASSERT_EQ(j.positions.size(), 3u);
  EXPECT_NEAR(j.positions[1].y(), 2.2, 1e-9);
  // Too far away: it stays.
  auto far = straight(41, 4.0, 35);
  EXPECT_NEAR(skeleton::place_joints(far, opt).positions[1].y(), 2.0, 1e-9);
}

// A skeleton that bends by 60° at y = 2.3 (no narrowing): the middle joint moves to the
// bend; a straight one keeps it in the middle.
TEST(Joints, InnerJointsMoveToANearbyBend) {
  auto sel = straight(41, 4.0);
  const Vector3d knee(0, 2.3, 0),
      dir(std::sin(std::numbers::pi / 3), std::cos(std::numbers::pi / 3), 0);
  for (auto& p : sel.skeleton)
    if (p.y() > knee.y()) p = knee + (p.y() - knee.y()) * dir;
  skeleton::JointOptions opt;
  opt.bones = 2;
  const auto j = skeleton::place_joints(sel, opt);
  ASSERT_EQ(j.positions.size(), 3u);
  EXPECT_NEAR((j.positions[1] - knee).norm(), 0, 1e-9);
  opt.min_bend_deg = 0;
  EXPECT_NEAR(skeleton::place_joints(sel, opt).positions[1].y(), 2.0, 0.11);
}

}  // namespace
}  // namespace sketchbone::testing
