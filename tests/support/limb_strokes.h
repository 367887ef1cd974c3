#pragma once
// Strokes along a limb as a person draws them (seed §4): the projection of the limb's true
// axis through the camera, which lands on the visible side of the limb, with a little hand
// jitter and, where the limb ends in a tip, a little past its silhouette.

#include <random>
#include <vector>

#include "core/camera.h"
#include "core/shapes.h"
#include "selection/surface_stroke.h"

namespace sketchbone::testing {

struct AlongStroke {
  double from = 0, to = 0;  // arc lengths along the axis (to < from draws it backwards)
  double jitter_px = 0.7;   // Gaussian, per sample
  double spacing_px = 3;    // about one sample per this many pixels
  double past_end_px = 0;   // drawn on beyond `to`, along the stroke's last direction
  unsigned seed = 1;
};

/// A screen stroke along the limb's axis between two arc lengths.
inline selection::ScreenStroke along_stroke(const Camera& camera, const Limb& limb,
                                            const AlongStroke& o) {
  // The axis's pixels, finely, then resampled at the drawing spacing.
  std::vector<Eigen::Vector2d> fine;
  const int steps = 2000;
  for (int i = 0; i <= steps; ++i) {
    const double s = o.from + (o.to - o.from) * i / steps;
    if (auto p = project_to_pixel(camera, limb.point_at(s))) fine.push_back(*p);
  }
  selection::ScreenStroke out;
  if (fine.size() < 2) return out;
  out.push_back(fine.front());
  double walked = 0;
  for (std::size_t i = 1; i < fine.size(); ++i) {
    walked += (fine[i] - fine[i - 1]).norm();
    if (walked >= o.spacing_px) {
      out.push_back(fine[i]);
      walked = 0;
    }
  }
  if ((out.back() - fine.back()).norm() > 1e-9) out.push_back(fine.back());
  if (o.past_end_px > 0 && out.size() >= 2) {
    const Eigen::Vector2d dir = (out.back() - out[out.size() - 2]).normalized();
    const Eigen::Vector2d end = out.back();
    for (double d = o.spacing_px; d <= o.past_end_px; d += o.spacing_px)
      out.push_back(end + d * dir);
  }
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0, o.jitter_px);
  if (o.jitter_px > 0)
    for (auto& p : out) p += Eigen::Vector2d(noise(rng), noise(rng));
  return out;
}

/// A limb whose axis ends at the centre of a rounded tip, carried on to the tip itself: the
/// cuts over the tip are measured against the axis they belong to.
inline Limb to_tip(Limb limb) {
  const double s = limb.length();
  limb.axis.push_back(limb.point_at(s) + limb.radius.back() * limb.tangent_at(s));
  limb.radius.push_back(limb.radius.back());
  return limb;
}

/// Two limbs joined into one axis: the first walked from its tip back to its start, then
/// the second from its start to its tip (a stroke spanning two prongs of the star).
inline Limb joined_limbs(const Limb& a, const Limb& b) {
  Limb j;
  j.name = a.name + "+" + b.name;
  for (std::size_t i = a.axis.size(); i-- > 0;) {
    j.axis.push_back(a.axis[i]);
    j.radius.push_back(a.radius[i]);
  }
  for (std::size_t i = 1; i < b.axis.size(); ++i) {
    j.axis.push_back(b.axis[i]);
    j.radius.push_back(b.radius[i]);
  }
  return j;
}

}  // namespace sketchbone::testing
