#include "selection/surface_stroke.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/numeric.h"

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

// The screen stroke resampled `spacing` pixels apart (or farther, to at most `max_samples`
// samples, which bounds the work whatever the stroke), so that the filter below works in
// pixels whatever the input's sampling. @return the samples and their spacing
std::pair<ScreenStroke, double> resample_screen(const ScreenStroke& in, double spacing,
                                                int max_samples) {
  double total = 0;
  for (std::size_t i = 1; i < in.size(); ++i) total += (in[i] - in[i - 1]).norm();
  if (in.size() < 2 || total <= 0) return {ScreenStroke(in.begin(), in.begin() + 1), spacing};
  spacing = std::max(spacing, total / std::max(2, max_samples - 1));
  const int count = std::max(2, static_cast<int>(std::ceil(total / spacing)) + 1);
  return {resample_evenly(in, std::min(count, std::max(2, max_samples))), spacing};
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
  return 2 * depth * std::tan(0.5 * camera.fov_y_deg * kDeg) / camera.height;
}

struct Sample {
  Vector2d pixel;
  RayHit hit;
  double arc = 0;  // screen arc length along the (resampled) stroke, parts joined
  std::size_t view = 0;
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

Status validate_stroke(const Camera& camera, const ScreenStroke& pixels) {
  if (pixels.empty()) return make_error("invalid_stroke", "the stroke has no points: draw one");
  const double w = camera.width, h = camera.height;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Vector2d& p = pixels[i];
    if (!p.allFinite()) {
      return make_error("invalid_stroke", "point " + std::to_string(i) +
                                              " of the stroke is NaN or infinite: draw it again");
    }
    if (p.x() < -w || p.x() > 2 * w || p.y() < -h || p.y() > 2 * h) {
      char where[96];
      std::snprintf(where, sizeof where, "(%.4g, %.4g)", p.x(), p.y());
      return make_error("invalid_stroke",
                        "point " + std::to_string(i) + " of the stroke, " + where +
                            ", lies far outside the " + std::to_string(camera.width) + " x " +
                            std::to_string(camera.height) + " view: draw the stroke on the view");
    }
  }
  return ok_status();
}

Result<SurfaceStroke> project_stroke(const MeshIndex& index, const Camera& camera,
                                     const ScreenStroke& pixels, const StrokeOptions& options) {
  return project_stroke(index, std::vector<StrokeView>{{camera, pixels}}, options);
}

Result<SurfaceStroke> project_stroke(const MeshIndex& index, const std::vector<StrokeView>& views,
                                     const StrokeOptions& options) {
  std::size_t pixel_count = 0;
  for (const auto& v : views) {
    if (auto ok = validate_camera_for(v.camera, index.centre, index.diagonal); !ok.ok())
      return ok.error();
    if (v.pixels.empty()) continue;  // a part may be empty; the whole stroke may not
    if (auto ok = validate_stroke(v.camera, v.pixels); !ok.ok()) return ok.error();
    pixel_count += v.pixels.size();
  }
  if (pixel_count == 0) return make_error("invalid_stroke", "the stroke has no points: draw one");
  const Mesh& mesh = *index.mesh;

  // Cast every sample. Where neighbouring hits lie far apart in 3D (grazing views near a
  // silhouette), bisect in pixels until they are close or the pixels are; a real jump to
  // another part of the surface stays a jump however finely it is bisected.
  const double spacing = options.spacing > 0 ? options.spacing : 0.5 * index.mean_edge;
  SurfaceStroke result;
  std::vector<std::optional<Sample>> samples;
  auto cast = [&](std::size_t view, const Vector2d& px, double arc) -> std::optional<Sample> {
    auto hit = index.caster.intersect(pixel_ray(views[view].camera, px));
    if (!hit) return std::nullopt;
    return Sample{px, *hit, arc, view};
  };
  // Bisection is bounded in all: a stroke that zigzags across silhouettes everywhere costs
  // a few casts a sample, not a thousand.
  long long bisections = 0, max_bisections = 4 * static_cast<long long>(options.max_samples);
  std::function<void(const Sample&, const Sample&, int)> refine = [&](const Sample& a,
                                                                      const Sample& b, int depth) {
    if (depth == 0 || (a.hit.point - b.hit.point).norm() <= 0.5 * spacing) return;
    if (++bisections > max_bisections) return;
    const auto mid = cast(b.view, 0.5 * (a.pixel + b.pixel), 0.5 * (a.arc + b.arc));
    if (!mid) return;
    refine(a, *mid, depth - 1);
    samples.push_back(mid);
    refine(*mid, b, depth - 1);
  };
  // Where the previous sample's point lies in another part's view (the pen's distance
  // from it there is how far the pen moved over the surface while the view turned).
  auto seen_in = [&](const Sample& s, std::size_t view) -> std::optional<Vector2d> {
    if (s.view == view) return s.pixel;
    return project_to_pixel(views[view].camera, s.hit.point);
  };
  double screen_total = 0;
  std::optional<Vector2d> last_pixel;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (views[v].pixels.empty()) continue;
    const auto [resampled, step_px] =
        resample_screen(views[v].pixels, options.max_sample_spacing_px, options.max_samples);
    const ScreenStroke dense = smooth(resampled, options.smoothing_px / step_px);
    for (std::size_t i = 0; i < dense.size(); ++i) {
      const Sample* prev = !samples.empty() && samples.back() ? &*samples.back() : nullptr;
      if (prev && prev->view != v) {
        // A new part: bisect from where the last point is seen now, in this part's view.
        const auto q = seen_in(*prev, v);
        screen_total += q ? (dense[i] - *q).norm() : 0;
        if (q) {
          if (auto bridge = cast(v, *q, screen_total); bridge) {
            if ((bridge->hit.point - prev->hit.point).norm() <= spacing + index.mean_edge)
              samples.push_back(bridge);
          }
        }
      } else if (last_pixel) {
        screen_total += (dense[i] - *last_pixel).norm();
      }
      last_pixel = dense[i];
      auto sample = cast(v, dense[i], screen_total);
      if (sample && !samples.empty() && samples.back() && samples.back()->view == v)
        refine(*samples.back(), *sample, 10);
      samples.push_back(sample);
    }
  }
  // Keep runs of hits that stay on one part of the surface.
  std::vector<std::vector<Sample>> runs(1);
  bool leading_miss = false;  // the stroke starts off the mesh
  for (const auto& sample : samples) {
    if (!sample) {
      leading_miss |= runs.size() == 1 && runs[0].empty();
      ++result.missed_samples;
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    auto& run = runs.back();
    if (!run.empty()) {
      const Vector3d& prev = run.back().hit.point;
      const auto seen = seen_in(run.back(), sample->view);
      const double step_px = seen ? (sample->pixel - *seen).norm() : 1e9;
      const double allowed = options.jump_factor * std::max(step_px, 0.01) *
                                 pixel_footprint(views[sample->view].camera, sample->hit.point) +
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
  std::size_t best_index = 0;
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
      best_index = static_cast<std::size_t>(&run - runs.data());
      best_len = len;
      best_gap = gap;
    }
  }
  if (!best) {
    return make_error("stroke_misses_mesh",
                      "no point of the stroke lies on the mesh: draw the stroke over the model");
  }
  result.cut_samples = static_cast<int>(total_hits - best->size());
  // Long enough: a few mean edges of surface, or from outline to outline — a thin limb
  // of a coarse mesh is only a few edges round. An end is at the outline where the stroke
  // goes on off the mesh or onto another part there, or where the surface under it is
  // within `outline_deg` of edge-on.
  const double min_len = options.min_length_edges * index.mean_edge;
  auto at_outline = [&](const Sample& end) {
    const Vector3d n = interpolated_normal(*index.mesh, end.hit.face, end.hit.barycentric);
    const Vector3d d = pixel_ray(views[end.view].camera, end.pixel).direction;
    return std::abs(n.dot(d)) < std::sin(options.outline_deg * kDeg);
  };
  const bool open_before = best_index > 0 || leading_miss;
  const bool open_after = best_index + 1 < runs.size();
  const bool across = best->size() >= 2 && (open_before || at_outline(best->front())) &&
                      (open_after || at_outline(best->back()));
  if (best->size() < 2 || best_len <= 0) {
    return make_error("stroke_too_short",
                      "the stroke has no length on the surface (its points land on one spot, "
                      "or only one of them on the mesh): draw it across the limb, from one side "
                      "of its outline to the other");
  }
  if (best_len < min_len && !across) {
    char text[160];
    std::snprintf(text, sizeof text, "%.4g units, at least %.4g (%g mean edges) needed", best_len,
                  min_len, options.min_length_edges);
    return make_error("stroke_too_short",
                      std::string("the stroke covers too little of the surface (") + text +
                          "): draw it longer, or across the limb from one side of its "
                          "outline to the other");
  }

  // Resample evenly by 3D arc length, casting again through interpolated pixels so every
  // point lies exactly on the surface.
  const auto& run = *best;
  std::vector<double> arc(run.size(), 0);
  for (std::size_t i = 1; i < run.size(); ++i)
    arc[i] = arc[i - 1] + (run[i].hit.point - run[i - 1].hit.point).norm();
  const int count = static_cast<int>(
      std::clamp(std::ceil(best_len / spacing) + 1, 3.0, std::max(3.0, 1.0 * options.max_samples)));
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
    const Sample& nearer = t < 0.5 ? run[seg - 1] : run[seg];
    const Camera& camera = views[nearer.view].camera;
    const auto chord_px = project_to_pixel(camera, chord);
    const Vector2d px = chord_px ? *chord_px : nearer.pixel;
    std::optional<RayHit> hit = index.caster.intersect(pixel_ray(camera, px));
    const RayHit& near = nearer.hit;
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
