#include "selection/surface_stroke.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

namespace sketchbone::selection {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// `count` points evenly spaced by arc length along a polyline of 2D or 3D points, ends kept.
template <class Point>
std::vector<Point> resample_evenly(const std::vector<Point>& points, int count) {
  std::vector<Point> out;
  if (points.empty() || count <= 0) return out;
  double total = 0;
  for (std::size_t i = 1; i < points.size(); ++i) total += (points[i] - points[i - 1]).norm();
  if (points.size() == 1 || count == 1 || total <= 0)
    return std::vector<Point>(std::max(count, 1), points[0]);
  std::size_t seg = 1;
  double acc = 0;  // arc length at points[seg - 1]
  for (int k = 0; k < count; ++k) {
    const double s = total * k / (count - 1);
    while (seg + 1 < points.size() && acc + (points[seg] - points[seg - 1]).norm() < s) {
      acc += (points[seg] - points[seg - 1]).norm();
      ++seg;
    }
    const double len = (points[seg] - points[seg - 1]).norm();
    const double t = len > 0 ? std::clamp((s - acc) / len, 0.0, 1.0) : 0.0;
    out.push_back(points[seg - 1] + t * (points[seg] - points[seg - 1]));
  }
  return out;
}

// The screen stroke resampled `spacing` pixels apart, so that the filter below works in
// pixels whatever the input's sampling.
ScreenStroke resample_screen(const ScreenStroke& in, double spacing) {
  double total = 0;
  for (std::size_t i = 1; i < in.size(); ++i) total += (in[i] - in[i - 1]).norm();
  if (in.size() < 2 || total <= 0) return ScreenStroke(in.begin(), in.begin() + 1);
  return resample_evenly(in, std::max(2, static_cast<int>(std::ceil(total / spacing)) + 1));
}

// Gaussian smoothing along the (evenly densified) stroke; the ends are kept in place.
ScreenStroke smooth(const ScreenStroke& in, double sigma_samples) {
  if (sigma_samples <= 0 || in.size() < 3) return in;
  const int radius = static_cast<int>(std::ceil(3 * sigma_samples));
  ScreenStroke out(in.size());
  const int n = static_cast<int>(in.size());
  for (int i = 0; i < n; ++i) {
    const int r = std::min({radius, i, n - 1 - i});  // symmetric window: ends stay put
    Vector2d sum = Vector2d::Zero();
    double wsum = 0;
    for (int k = -r; k <= r; ++k) {
      const double w = std::exp(-0.5 * k * k / (sigma_samples * sigma_samples));
      sum += w * in[i + k];
      wsum += w;
    }
    out[i] = sum / wsum;
  }
  return out;
}

// World size of one pixel at a point, for the jump test.
double pixel_footprint(const Camera& camera, const Vector3d& p) {
  if (camera.orthographic()) return camera.ortho_height / camera.height;
  const double depth = std::max(1e-9, view_depth(camera, p));
  return 2 * depth * std::tan(0.5 * camera.fov_y_deg * std::numbers::pi / 180) / camera.height;
}

struct Sample {
  Vector2d pixel;
  RayHit hit;
  double arc = 0;  // screen arc length along the (resampled) stroke
};

}  // namespace

double polyline_length(const std::vector<Vector3d>& points) {
  double l = 0;
  for (std::size_t i = 1; i < points.size(); ++i) l += (points[i] - points[i - 1]).norm();
  return l;
}

std::vector<Vector3d> resample_polyline(const std::vector<Vector3d>& points, int count) {
  return resample_evenly(points, count);
}

Result<SurfaceStroke> project_stroke(const MeshIndex& index, const Camera& camera,
                                     const ScreenStroke& pixels, const StrokeOptions& options) {
  if (pixels.empty()) return make_error("invalid_stroke", "the stroke has no points: draw one");
  for (const auto& p : pixels) {
    if (!p.allFinite())
      return make_error("invalid_stroke",
                        "the stroke has a NaN or infinite pixel position: draw it again");
  }
  const Mesh& mesh = *index.mesh;
  const ScreenStroke dense = smooth(resample_screen(pixels, options.max_sample_spacing_px),
                                    options.smoothing_px / options.max_sample_spacing_px);

  // Cast every sample. Where neighbouring hits lie far apart in 3D (grazing views near a
  // silhouette), bisect in pixels until they are close or the pixels are; a real jump to
  // another part of the surface stays a jump however finely it is bisected.
  const double spacing = options.spacing > 0 ? options.spacing : 0.5 * index.mean_edge;
  SurfaceStroke result;
  std::vector<std::optional<Sample>> samples;
  auto cast = [&](const Vector2d& px, double arc) -> std::optional<Sample> {
    auto hit = index.caster.intersect(pixel_ray(camera, px));
    if (!hit) return std::nullopt;
    return Sample{px, *hit, arc};
  };
  std::function<void(const Sample&, const Sample&, int)> refine = [&](const Sample& a,
                                                                      const Sample& b, int depth) {
    if (depth == 0 || (a.hit.point - b.hit.point).norm() <= 0.5 * spacing) return;
    const auto mid = cast(0.5 * (a.pixel + b.pixel), 0.5 * (a.arc + b.arc));
    if (!mid) return;
    refine(a, *mid, depth - 1);
    samples.push_back(mid);
    refine(*mid, b, depth - 1);
  };
  double screen_total = 0;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    if (i) screen_total += (dense[i] - dense[i - 1]).norm();
    auto sample = cast(dense[i], screen_total);
    if (sample && !samples.empty() && samples.back()) refine(*samples.back(), *sample, 10);
    samples.push_back(sample);
  }
  // Keep runs of hits that stay on one part of the surface.
  std::vector<std::vector<Sample>> runs(1);
  for (const auto& sample : samples) {
    if (!sample) {
      ++result.missed_samples;
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    auto& run = runs.back();
    if (!run.empty()) {
      const Vector3d& prev = run.back().hit.point;
      const double step_px = (sample->pixel - run.back().pixel).norm();
      const double allowed = options.jump_factor * std::max(step_px, 0.01) *
                                 pixel_footprint(camera, sample->hit.point) +
                             index.mean_edge;
      if ((sample->hit.point - prev).norm() > allowed ||
          index.face_component(sample->hit.face) != index.face_component(run.back().hit.face)) {
        runs.emplace_back();
      }
    }
    runs.back().push_back(*sample);
  }
  // The part drawn on is the run under the middle of the screen stroke: a person centres
  // a stroke on what they mean and overshoots its silhouettes, where the rays may land on
  // whatever lies behind (a body behind a leg can be the longer run). When the middle
  // misses, the longest run in 3D.
  const std::vector<Sample>* best = nullptr;
  double best_len = -1, best_gap = 1e300;
  std::size_t total_hits = 0;
  for (const auto& run : runs) {
    total_hits += run.size();
    if (run.empty()) continue;
    double len = 0;
    for (std::size_t i = 1; i < run.size(); ++i)
      len += (run[i].hit.point - run[i - 1].hit.point).norm();
    // Screen distance of the run from the stroke's middle (0 when it covers it).
    const double lo = run.front().arc, hi = run.back().arc;
    const double mid = 0.5 * screen_total;
    const double gap = mid < std::min(lo, hi)
                           ? std::min(lo, hi) - mid
                           : (mid > std::max(lo, hi) ? mid - std::max(lo, hi) : 0);
    const bool covers = gap == 0;
    const bool better = best == nullptr || (covers && best_gap > 0) ||
                        (covers == (best_gap == 0) && len > best_len);
    if (better) {
      best = &run;
      best_len = len;
      best_gap = gap;
    }
  }
  if (!best) {
    return make_error("stroke_misses_mesh",
                      "no point of the stroke lies on the mesh: draw the stroke over the model");
  }
  result.cut_samples = static_cast<int>(total_hits - best->size());
  const double min_len = options.min_length_edges * index.mean_edge;
  if (best->size() < 2 || best_len < min_len) {
    return make_error("stroke_too_short", "the stroke covers too little of the surface (" +
                                              std::to_string(best_len) + " units, at least " +
                                              std::to_string(min_len) +
                                              " needed): draw a longer stroke");
  }

  // Resample evenly by 3D arc length, casting again through interpolated pixels so every
  // point lies exactly on the surface.
  const auto& run = *best;
  std::vector<double> arc(run.size(), 0);
  for (std::size_t i = 1; i < run.size(); ++i)
    arc[i] = arc[i - 1] + (run[i].hit.point - run[i - 1].hit.point).norm();
  const int count = std::max(3, static_cast<int>(std::ceil(best_len / spacing)) + 1);
  std::size_t seg = 1;
  for (int k = 0; k < count; ++k) {
    const double s = best_len * k / (count - 1);
    while (seg + 1 < run.size() && arc[seg] < s) ++seg;
    const double len = arc[seg] - arc[seg - 1];
    const double t = len > 0 ? std::clamp((s - arc[seg - 1]) / len, 0.0, 1.0) : 0.0;
    // Interpolate along the 3D chord and cast through its pixel: at grazing angles a pixel
    // spans much surface, so interpolating pixels would space the points unevenly.
    const Vector3d chord =
        run[seg - 1].hit.point + t * (run[seg].hit.point - run[seg - 1].hit.point);
    const auto chord_px = project_to_pixel(camera, chord);
    const Vector2d px =
        chord_px ? *chord_px : run[seg - 1].pixel + t * (run[seg].pixel - run[seg - 1].pixel);
    std::optional<RayHit> hit = index.caster.intersect(pixel_ray(camera, px));
    const RayHit& near = t < 0.5 ? run[seg - 1].hit : run[seg].hit;
    if (!hit || (hit->point - near.point).norm() > len + index.mean_edge) hit = near;
    SurfacePoint sp;
    sp.face = hit->face;
    sp.barycentric = hit->barycentric;
    sp.point = hit->point;
    sp.normal = interpolated_normal(mesh, hit->face, hit->barycentric);
    result.points.push_back(sp);
  }
  std::vector<Vector3d> pts;
  for (const auto& p : result.points) pts.push_back(p.point);
  result.length = polyline_length(pts);
  return result;
}

}  // namespace sketchbone::selection
