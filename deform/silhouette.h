#pragma once
// A part of the posed mesh as a view sees it (issue 17: "the posed silhouette in each
// target's view within the fit budget"). The skeleton's fit sees the bones; it does not see
// a part turned about its own bone, which a flat part (a hand) shows edge-on in one pose
// and palm out in the other, nor does it see the part beyond the tip. Here a part's faces,
// projected into a view's pixels, cover a region; how far its silhouette moved between two
// poses is how far each point of one lies outside the other's region, both ways. A round
// part turned about its axis covers the same region and has moved nothing.

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sketchbone::deform {

/// The pixels a set of projected faces covers, on a grid of cells over a frame (a pixel
/// each, or coarser over a large frame).
class ViewRegion {
 public:
  /// `faces` index `pixels` (a part's points in a view; a face with a corner that is not
  /// finite is left out). The grid spans `frame`, in cells at least `cell` pixels wide and
  /// at most `max_cells` along a side.
  ViewRegion(const std::vector<Eigen::Vector2d>& pixels,
             const std::vector<std::array<int, 3>>& faces, const Eigen::AlignedBox2d& frame,
             double cell = 1, int max_cells = 2048);

  /// How far p lies outside the region, in pixels: 0 in a cell it covers, else to the
  /// nearest cell it covers; `cap` where that is farther (or it covers nothing).
  double distance(const Eigen::Vector2d& p, double cap) const;

  bool empty() const { return empty_; }

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1;
  int width_ = 0, height_ = 0;
  bool empty_ = true;
  std::vector<unsigned char> covered_;  // per cell, row by row
};

/// How far a part's silhouette moved in a view between two poses: the rms, over the
/// `samples` of both poses' points, of each point's distance outside the other pose's
/// region (`before` and `after` index the same points), to within about a cell (each
/// point's distance is to the nearest cell covered; a pixel, over a part up to 1300
/// pixels across). Points that are not finite are skipped. Where `enough` is above 0, the
/// distances are taken up to `enough * sqrt(2 * samples)`: where one is that far, or their
/// squares add up past its square, the rms is past `enough`, and that bound is returned
/// (so whether it is within `enough` is told, and no more is measured).
double silhouette_moved(const std::vector<Eigen::Vector2d>& before,
                        const ViewRegion& before_region,
                        const std::vector<Eigen::Vector2d>& after, const ViewRegion& after_region,
                        const std::vector<int>& samples, double enough);

/// The frame a part's grid spans in a view: its points' box grown by a quarter of its size
/// and by `margin` pixels, so the part can move within it (beyond it, distances are at
/// least what they are).
Eigen::AlignedBox2d part_frame(const std::vector<Eigen::Vector2d>& pixels, double margin = 16);

}  // namespace sketchbone::deform
