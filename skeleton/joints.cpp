#include "skeleton/joints.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/numeric.h"

namespace sketchbone::skeleton {

using Eigen::Vector3d;

Joints place_joints(const selection::Selection& selection, const JointOptions& options) {
  std::vector<Vector3d> pts = selection.skeleton;
  std::vector<double> area;
  for (const auto& c : selection.cuts) area.push_back(c.area);
  const bool reversed = !selection.root_at_first;
  if (reversed) {
    std::reverse(pts.begin(), pts.end());
    std::reverse(area.begin(), area.end());
  }
  Joints joints;
  const std::size_t n = pts.size();
  if (n < 2) {
    joints.positions = pts;
    joints.skeleton_param.assign(n, 0);
    return joints;
  }
  std::vector<double> arc(n, 0);
  for (std::size_t i = 1; i < n; ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double total = arc.back();
  int bones = options.bones;
  double mean_c = 0;
  for (const auto& c : selection.cuts) mean_c += c.circumference;
  mean_c /= static_cast<double>(std::max<std::size_t>(selection.cuts.size(), 1));
  const double radius = mean_c / (2 * std::numbers::pi);
  if (bones <= 0) {
    const double diameter = 2 * radius;
    bones = clamped_round(total / (3 * diameter), 1, 8);
  }
  // Index (fractional) along the polyline at arc length s.
  auto param_at = [&](double s) {
    const std::size_t i =
        std::min<std::size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin(), n - 1);
    const std::size_t seg = std::max<std::size_t>(i, 1) - 1;
    const double len = arc[seg + 1] - arc[seg];
    return static_cast<double>(seg) + (len > 0 ? std::clamp((s - arc[seg]) / len, 0.0, 1.0) : 0);
  };
  auto point_at = [&](double param) {
    const std::size_t seg = std::min<std::size_t>(static_cast<std::size_t>(param), n - 2);
    const double t = param - static_cast<double>(seg);
    return Vector3d(pts[seg] + t * (pts[seg + 1] - pts[seg]));
  };
  const double bone = total / bones;
  for (int j = 0; j <= bones; ++j) {
    double s = bone * j;
    if (j > 0 && j < bones && options.narrowing_window > 0) {
      // Move toward the narrowest cut within the window, if it is a real local minimum.
      const double lo = s - options.narrowing_window * bone,
                   hi = s + options.narrowing_window * bone;
      std::size_t best = n;
      for (std::size_t i = 1; i + 1 < n; ++i) {
        if (arc[i] < lo || arc[i] > hi) continue;
        if (area[i] < area[i - 1] && area[i] <= area[i + 1] && (best == n || area[i] < area[best]))
          best = i;
      }
      if (best < n) {
        s = arc[best];
      } else if (options.min_bend_deg > 0) {
        // No narrowing: the sharpest bend within the window, if it bends enough. The turn
        // at i is measured between points about a limb radius before and after it.
        const double reach = std::max(0.5 * radius, 1e-12);
        double sharpest = options.min_bend_deg * kDeg;
        for (std::size_t i = 1; i + 1 < n; ++i) {
          if (arc[i] < lo || arc[i] > hi) continue;
          std::size_t a = i, b = i;
          while (a > 0 && arc[i] - arc[a] < reach) --a;
          while (b + 1 < n && arc[b] - arc[i] < reach) ++b;
          const Vector3d in = pts[i] - pts[a], out = pts[b] - pts[i];
          if (in.norm() <= 0 || out.norm() <= 0) continue;
          const double turn =
              std::acos(std::clamp(in.normalized().dot(out.normalized()), -1.0, 1.0));
          if (turn > sharpest) {
            sharpest = turn;
            best = i;
          }
        }
        if (best < n) s = arc[best];
      }
    }
    const double param = param_at(s);
    joints.positions.push_back(point_at(param));
    joints.skeleton_param.push_back(reversed ? static_cast<double>(n - 1) - param : param);
  }
  return joints;
}

}  // namespace sketchbone::skeleton
