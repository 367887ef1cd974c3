#pragma once
// Core's one adapter to Embree besides the ray caster: the device (Embree's threads and
// memory), shared by handle, and a BVH over axis-aligned boxes for overlap queries (the
// self-intersection test's candidate pairs). No header of the project includes Embree.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/result.h"

namespace sketchbone {

/// An Embree device. Copies share it; it lives as long as its last copy (and every BVH
/// built with it holds one).
class BvhDevice {
 public:
  /// @return a new device, or Error{ray_caster_failed}
  static Result<BvhDevice> create();

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  explicit BvhDevice(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

/// Index pairs (i of the first tree, j of the second) whose boxes overlap, a batch at a time.
using OverlapVisitor = std::function<void(std::span<const std::pair<int, int>>)>;

/// A BVH over boxes: primitive i is boxes[i], kept as single-precision boxes that contain it.
class BoxTree {
 public:
  /// @return the tree, or Error{ray_caster_failed}
  static Result<BoxTree> build(const BvhDevice& device,
                               const std::vector<Eigen::AlignedBox3d>& boxes);

  BoxTree(BoxTree&&) noexcept;
  BoxTree& operator=(BoxTree&&) noexcept;
  ~BoxTree();

  std::size_t size() const;

  /// Calls `visit` with the pairs of overlapping boxes of `a` and `b`, touching included
  /// (of a tree with itself: the pairs of distinct boxes, in either order or both). The
  /// calls come from Embree's threads, concurrently: `visit` must be safe for that.
  friend void overlapping_boxes(const BoxTree& a, const BoxTree& b, const OverlapVisitor& visit);

 private:
  struct Impl;
  explicit BoxTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

void overlapping_boxes(const BoxTree& a, const BoxTree& b, const OverlapVisitor& visit);

}  // namespace sketchbone
