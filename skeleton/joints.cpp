#include "skeleton/joints.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/numeric.h"

namespace sketchbone::skeleton {

using Eigen::Vector3d;

namespace {

// The turn of the polyline at i, between points about `reach` before and after it.
double turn_at(const std::vector<Vector3d>& pts, const std::vector<double>& arc, std::size_t i,
               double reach) {
  const std::size_t n = pts.size();
  std::size_t a = i, b = i;
  while (a > 0 && arc[i] - arc[a] < reach) --a;
  while (b + 1 < n && arc[b] - arc[i] < reach) ++b;
  const Vector3d in = pts[i] - pts[a], out = pts[b] - pts[i];
  if (in.norm() <= 0 || out.norm() <= 0) return 0;
  return std::acos(std::clamp(in.normalized().dot(out.normalized()), -1.0, 1.0));
}

// The automatic bone count (README, "Deformation"): one bone per two mean diameters of
// the limb, at least two for a limb longer than one and a half diameters (one bone cannot
// follow a curved target: a camel's neck is about two diameters long), and at least one more than the limb's features: narrowings
// (a cut area a fifth below the widest within a diameter on both sides: a knee, a
// knuckle) and bends (a turn of 25 degrees or more within a radius), a diameter apart and
// away from the ends.
int automatic_bones(const std::vector<Vector3d>& pts, const std::vector<double>& area,
                    const std::vector<double>& arc, double radius, const JointOptions& options) {
  const std::size_t n = pts.size();
  const double diameter = std::max(2 * radius, 1e-12);
  const double total = arc.back();
  const double aspect = total / diameter;
  int bones = clamped_round(aspect / options.diameters_per_bone, 1, options.max_auto_bones);
  if (aspect > options.two_bones_from) bones = std::max(bones, 2);
  std::vector<double> features;  // arc lengths
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (arc[i] < diameter || total - arc[i] < diameter) continue;
    double before = 0, after = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (arc[k] < arc[i] && arc[i] - arc[k] <= diameter) before = std::max(before, area[k]);
      if (arc[k] > arc[i] && arc[k] - arc[i] <= diameter) after = std::max(after, area[k]);
    }
    const bool narrowing =
        area[i] <= area[i - 1] && area[i] <= area[i + 1] && area[i] < 0.8 * std::min(before, after);
    const bool bend = turn_at(pts, arc, i, radius) >= options.feature_bend_deg * kDeg &&
                      turn_at(pts, arc, i, radius) >= turn_at(pts, arc, i - 1, radius) &&
                      turn_at(pts, arc, i, radius) >= turn_at(pts, arc, i + 1, radius);
    if (!narrowing && !bend) continue;
    if (!features.empty() && arc[i] - features.back() < diameter) continue;
    features.push_back(arc[i]);
  }
  bones = std::max(bones, static_cast<int>(features.size()) + 1);
  return std::clamp(bones, 1, options.max_auto_bones);
}

}  // namespace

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
  if (bones <= 0) bones = automatic_bones(pts, area, arc, radius, options);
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
          const double turn = turn_at(pts, arc, i, reach);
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

BoneRoom bone_room(const selection::Selection& selection, const Joints& joints) {
  BoneRoom room;
  const auto& cuts = selection.cuts;
  if (cuts.empty() || joints.positions.size() < 2) return room;
  auto radius_at = [&](double param) {
    const auto i = static_cast<std::size_t>(
        std::clamp(std::lround(param), 0L, static_cast<long>(cuts.size()) - 1));
    return cuts[i].circumference / (2 * std::numbers::pi);
  };
  double largest = 0, length = 0;
  for (const auto& c : cuts) largest = std::max(largest, c.circumference / (2 * std::numbers::pi));
  room.ratio = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b + 1 < joints.positions.size(); ++b) {
    const double l = (joints.positions[b + 1] - joints.positions[b]).norm();
    length += l;
    const double r = std::max(radius_at(joints.skeleton_param[b]),
                              radius_at(joints.skeleton_param[b + 1]));
    if (r > 0 && l / r < room.ratio) {
      room.ratio = l / r;
      room.bone = static_cast<int>(b);
    }
  }
  room.most_bones = largest > 0 ? std::max(1, static_cast<int>(length / largest)) : 1;
  return room;
}

}  // namespace sketchbone::skeleton
