// The box tree against a brute-force overlap of the same boxes.

#include "core/bvh.h"

#include <mutex>
#include <random>
#include <set>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using Box = Eigen::AlignedBox3d;

std::set<std::pair<int, int>> overlaps(const BoxTree& a, const BoxTree& b) {
  std::mutex lock;
  std::set<std::pair<int, int>> out;
  overlapping_boxes(a, b, [&](std::span<const std::pair<int, int>> batch) {
    std::lock_guard<std::mutex> guard(lock);
    out.insert(batch.begin(), batch.end());
  });
  return out;
}

TEST(BoxTree, FindsEveryOverlapAndNoOther) {
  const BvhDevice device = test_device();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(0, 10), size(0.01, 1);
  std::vector<Box> first, second;
  for (int i = 0; i < 300; ++i) {
    const Vector3d lo(at(rng), at(rng), at(rng));
    (i % 2 ? first : second).emplace_back(lo, lo + Vector3d(size(rng), size(rng), size(rng)));
  }
  const auto a = BoxTree::build(device, first);
  const auto b = BoxTree::build(device, second);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->size(), first.size());
  std::set<std::pair<int, int>> expected;
  for (std::size_t i = 0; i < first.size(); ++i)
    for (std::size_t j = 0; j < second.size(); ++j)
      if (first[i].intersects(second[j])) expected.emplace(int(i), int(j));
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(overlaps(*a, *b), expected);
}

// Boxes that only touch overlap: the float boxes are rounded outward, never inward.
TEST(BoxTree, TouchingBoxesOverlap) {
  const BvhDevice device = test_device();
  const double x = 0.1;  // not a float
  const auto a = BoxTree::build(device, {Box(Vector3d(0, 0, 0), Vector3d(x, 1, 1))});
  const auto b = BoxTree::build(device, {Box(Vector3d(x, 0, 0), Vector3d(1, 1, 1))});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(overlaps(*a, *b), (std::set<std::pair<int, int>>{{0, 0}}));
}

// A box with a NaN overlaps nothing (not even a box round it); an empty tree, nothing.
TEST(BoxTree, InvalidBoxesAndEmptyTreesFindNothing) {
  const BvhDevice device = test_device();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto a = BoxTree::build(device, {Box(Vector3d(nan, 0.2, 0.2), Vector3d(0.5, 0.5, 0.5)),
                                         Box(Vector3d(0, 0, 0), Vector3d(1, 1, 1))});
  const auto empty = BoxTree::build(device, {});
  ASSERT_TRUE(a.ok() && empty.ok());
  const auto self = overlaps(*a, *a);
  EXPECT_EQ(self.count({0, 1}) + self.count({1, 0}), 0u);
  EXPECT_TRUE(overlaps(*a, *empty).empty());
  EXPECT_TRUE(overlaps(*empty, *a).empty());
}

}  // namespace
}  // namespace sketchbone::testing
