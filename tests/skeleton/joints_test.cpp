#include "skeleton/joints.h"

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

TEST(Joints, AutomaticCountFollowsTheLimbsProportions) {
  // Diameter 1/pi: about one bone per three diameters.
  const double diameter = 1.0 / std::numbers::pi;
  for (double length : {0.5, 3.0, 8.0}) {
    const auto j = skeleton::place_joints(straight(61, length));
    const int bones = std::clamp(static_cast<int>(std::round(length / (3 * diameter))), 1, 8);
    EXPECT_EQ(j.positions.size(), static_cast<std::size_t>(bones + 1)) << length;
  }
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
