#include "selection/two_stroke.h"

#include "core/numeric.h"
#include "core/parallel.h"
#include "core/stage_clock.h"
#include "selection/one_stroke.h"
#include "selection/quality.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>

namespace sketchbone::selection {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Winding-number test of q (in the plane) against a polygon in the same plane.
bool inside_polygon(const Plane& plane, const Cut& cut, const Vector3d& q) {
  const auto [u, v] = plane_basis(plane.normal);
  const Vector2d p(q.dot(u), q.dot(v));
  int winding = 0;
  const std::size_t n = cut.polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2d a(cut.polygon[i].dot(u), cut.polygon[i].dot(v));
    const Vector2d b(cut.polygon[(i + 1) % n].dot(u), cut.polygon[(i + 1) % n].dot(v));
    const double side = (b - a).x() * (p - a).y() - (p - a).x() * (b - a).y();
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && side > 0) ++winding;
    } else if (b.y() <= p.y() && side < 0) {
      --winding;
    }
  }
  return winding != 0;
}

bool polygon_pierces(const Cut& a, const Plane& pb, const Cut& b) {
  const std::size_t n = a.polygon.size();
  const std::size_t segs = a.closed ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) {
    const Vector3d& p = a.polygon[i];
    const Vector3d& q = a.polygon[(i + 1) % n];
    const double dp = pb.signed_distance(p), dq = pb.signed_distance(q);
    if ((dp < 0) == (dq < 0)) continue;
    const Vector3d x = p + (dp / (dp - dq)) * (q - p);
    if (inside_polygon(pb, b, x)) return true;
  }
  return false;
}

int automatic_anchor_count(double geodesic_length, const Cut& a, const Cut& b) {
  const double radius = 0.5 * (a.circumference + b.circumference) / (4 * std::numbers::pi);
  const double spacing = std::max(radius / 3, 1e-12);
  return clamped_round(geodesic_length / spacing + 1, 8, 96);
}

}  // namespace

bool cuts_cross(const Plane& pa, const Cut& a, const Plane& pb, const Cut& b) {
  return polygon_pierces(a, pb, b) || polygon_pierces(b, pa, a);
}

namespace {

Result<Selection> select_between(const MeshIndex& index, const SurfaceStroke& first,
                                 const SurfaceStroke& last, const TwoStrokeOptions& options,
                                 const Camera* first_camera, const Camera* last_camera);

}  // namespace

Result<Selection> select_two_strokes(const MeshIndex& index, const Camera& camera,
                                     const ScreenStroke& first, const ScreenStroke& last,
                                     const TwoStrokeOptions& options) {
  return select_two_strokes(index, std::vector<StrokeView>{{camera, first}},
                            std::vector<StrokeView>{{camera, last}}, options);
}

Result<Selection> select_two_strokes(const MeshIndex& index, const std::vector<StrokeView>& first,
                                     const std::vector<StrokeView>& last,
                                     const TwoStrokeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto a = project_stroke(index, first, options.stroke);
  if (!a.ok()) return make_error(a.error().code, "first stroke: " + a.error().message);
  auto b = project_stroke(index, last, options.stroke);
  if (!b.ok()) return make_error(b.error().code, "second stroke: " + b.error().message);
  // A stroke across a limb drawn through one view that crosses itself is refused, as one
  // along it is (seed §6); a turn back is not a defect across a limb (drawn past the
  // outline and back).
  for (const auto& [views, which] : {std::pair{&first, "first"}, std::pair{&last, "second"}})
    if (views->size() == 1) {
      const Status shape = check_stroke_shape(views->front().pixels);
      if (!shape.ok() && shape.error().code == "stroke_has_loop")
        return make_error(shape.error().code, std::string(which) + " stroke: " + shape.error().message);
    }
  const double projection_ms = ms_since(t0);
  // A stroke seen through one camera can be just its viewing plane; one drawn while the
  // view turned cannot.
  auto camera_of = [](const std::vector<StrokeView>& views) {
    return views.size() == 1 ? &views.front().camera : nullptr;
  };
  auto sel = select_between(index, *a, *b, options, camera_of(first), camera_of(last));
  if (sel.ok()) sel->timings_ms.insert(sel->timings_ms.begin(), {"projection", projection_ms});
  return sel;
}

Result<Selection> select_two_strokes(const MeshIndex& index, const SurfaceStroke& first,
                                     const SurfaceStroke& last, const TwoStrokeOptions& options,
                                     const Camera* camera) {
  return select_between(index, first, last, options, camera, camera);
}

namespace {

Result<Selection> select_between(const MeshIndex& index, const SurfaceStroke& first,
                                 const SurfaceStroke& last, const TwoStrokeOptions& options,
                                 const Camera* first_camera, const Camera* last_camera) {
  const Mesh& mesh = *index.mesh;
  Selection sel;
  sel.mode = SelectionMode::kTwoStrokes;
  sel.method = OneStrokeMethod::kDp;
  sel.end_planes = options.end_planes.method;
  StageClock clock(&sel.timings_ms);
  if (auto w = validate_weights(options.weights); !w.ok()) return w.error();
  for (const auto* s : {&first, &last}) {
    std::vector<Vector3d> pts;
    for (const auto& p : s->points) pts.push_back(p.point);
    sel.surface_strokes.push_back(std::move(pts));
  }
  if (index.face_component(first.points.front().face) !=
      index.face_component(last.points.front().face)) {
    return make_error("strokes_on_separate_components",
                      "the two strokes lie on separate parts of the mesh: draw both across the "
                      "same limb");
  }

  // End planes and their cuts (§5.1 / §5.3).
  auto end_a = end_plane_from_stroke(mesh, first, options.end_planes, first_camera);
  if (!end_a.ok()) return make_error(end_a.error().code, "first stroke: " + end_a.error().message);
  auto end_b = end_plane_from_stroke(mesh, last, options.end_planes, last_camera);
  if (!end_b.ok()) return make_error(end_b.error().code, "second stroke: " + end_b.error().message);
  for (const auto* e : {&*end_a, &*end_b}) {
    const std::string which = e == &*end_a ? "first stroke: " : "second stroke: ";
    for (const auto& note : e->notes) sel.notes.push_back(which + note);
    for (const auto& warning : e->warnings) sel.warnings.push_back(which + warning);
  }
  clock.lap("end_planes");
  const double overlap_scale = 0.05 * std::min(end_a->cut.circumference, end_b->cut.circumference);
  if (cuts_cross(end_a->plane, end_a->cut, end_b->plane, end_b->cut) ||
      (end_a->cut.centroid - end_b->cut.centroid).norm() < overlap_scale) {
    return make_error("overlapping_ends",
                      "the two end cuts overlap: draw the second stroke farther along the limb "
                      "so that the cuts do not touch");
  }

  // The region between the end cuts. Should the natural refinement of an axis-method end
  // plane leave the region ill-defined (near a handle of the mesh, say), the planes as the
  // sweep chose them are tried before giving up.
  auto roi = region_between_cuts(mesh, end_a->cut, end_b->cut);
  if (!roi.ok() && (end_a->unrefined || end_b->unrefined)) {
    for (auto* e : {&*end_a, &*end_b}) {
      if (!e->unrefined) continue;
      e->plane = e->unrefined->first;
      e->cut = e->unrefined->second;
      e->unrefined.reset();
    }
    roi = region_between_cuts(mesh, end_a->cut, end_b->cut);
    if (roi.ok())
      sel.warnings.push_back(
          "the refined end planes did not separate the region; the planes "
          "before refinement were used");
  }
  if (!roi.ok()) return roi.error();
  clock.lap("roi");

  // The skeleton's projection on the surface: the geodesic between the end cuts (§5).
  auto path = shortest_path(mesh, cut_path_ends(mesh, end_a->cut), cut_path_ends(mesh, end_b->cut),
                            &roi->face_in, options.geodesic);
  if (!path.ok()) return path.error();
  clock.lap("geodesic");
  if (path->points.size() < 2 || path->length <= 0)
    return make_error("overlapping_ends", "the two end cuts touch: draw the strokes apart");

  // Anchors along it; the ends are the end planes, oriented along the path.
  const int count = options.anchors > 0
                        ? std::max(options.anchors, 3)
                        : automatic_anchor_count(path->length, end_a->cut, end_b->cut);
  const std::vector<Anchor> anchors = anchors_along(mesh, path->points, path->faces, count);
  clock.lap("anchors");

  auto end_candidate = [&](const EndPlane& e, const Anchor& anchor) {
    Plane p = e.plane;
    Cut c = e.cut;
    if (p.normal.dot(anchor.tangent) < 0) flip_cut(mesh, p, c);
    return make_candidate(anchor, 0, 0, p, std::move(c), options.candidates.samples);
  };
  std::vector<std::vector<Candidate>> layers;
  layers.push_back({end_candidate(*end_a, anchors.front())});
  CandidateOptions cand = options.candidates;
  cand.cut.face_mask = &roi->face_in;
  cand.cut.max_circumference =
      options.max_cut_growth * std::max(end_a->cut.circumference, end_b->cut.circumference);
  std::vector<std::vector<Candidate>> inner(anchors.size() - 2);
  parallel_for(
      inner.size(), [&](std::size_t i) { inner[i] = candidates_at(mesh, anchors[i + 1], cand); },
      options.threads);
  int dropped = 0;
  std::vector<std::size_t> layer_anchor{0};  // the anchor of each layer
  for (std::size_t i = 0; i < inner.size(); ++i) {
    if (inner[i].empty()) {
      ++dropped;
      continue;
    }
    layers.push_back(std::move(inner[i]));
    layer_anchor.push_back(i + 1);
  }
  layers.push_back({end_candidate(*end_b, anchors.back())});
  layer_anchor.push_back(anchors.size() - 1);
  if (dropped)
    sel.warnings.push_back(std::to_string(dropped) +
                           " anchors had no cut inside the region and were skipped");
  clock.lap("cuts");

  DpResult dp = least_cost_path(layers, options.weights);
  clock.lap("optimisation");

  // Alternating passes, as one stroke's (seed §4.6): the inner planes' turn in the tangent
  // plane (alpha) with their tilt kept, then the tilt again with the new turn. The
  // geodesic runs along the limb's surface, not always along its axis, so alpha = 90° to
  // it is a guess; the ends stay fixed.
  if (options.alpha_passes && layers.size() > 2) {
    const double half_pi = std::numbers::pi / 2;
    std::vector<double> alphas;
    const int k = static_cast<int>(std::floor(options.alpha_span_deg / options.alpha_step_deg));
    for (int i = -k; i <= k; ++i) alphas.push_back(half_pi + i * options.alpha_step_deg * kDeg);
    const std::vector<double> betas = candidate_betas(cand);
    // Sizes stay relative to the shortest cut found at the anchor in any pass.
    std::vector<double> shortest(layers.size(), std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < layers.size(); ++i)
      for (const auto& c : layers[i]) shortest[i] = std::min(shortest[i], c.cut.circumference);
    auto pass =
        [&](const std::function<std::pair<std::vector<double>, std::vector<double>>(std::size_t)>&
                grid) {
          std::vector<std::vector<Candidate>> next = layers;
          bool complete = true;
          parallel_for(
              layers.size() - 2,
              [&](std::size_t j) {
                const std::size_t i = j + 1;
                const auto [as, bs] = grid(i);
                auto layer = candidates_over(mesh, anchors[layer_anchor[i]], as, bs, cand);
                for (const auto& c : layer)
                  shortest[i] = std::min(shortest[i], c.cut.circumference);
                for (auto& c : layer)
                  c.relative_size = shortest[i] > 0 ? c.cut.circumference / shortest[i] - 1 : 0;
                next[i] = std::move(layer);
              },
              options.threads);
          for (const auto& l : next) complete = complete && !l.empty();
          return complete ? std::optional(std::move(next)) : std::nullopt;
        };
    auto turned = pass([&](std::size_t i) {
      return std::make_pair(alphas, std::vector{layers[i][dp.choice[i]].beta});
    });
    std::optional<std::vector<std::vector<Candidate>>> tilted;
    if (turned) {
      const DpResult alpha_dp = least_cost_path(*turned, options.weights);
      tilted = pass([&](std::size_t i) {
        return std::make_pair(std::vector{(*turned)[i][alpha_dp.choice[i]].alpha}, betas);
      });
    }
    if (tilted) {
      layers = std::move(*tilted);
      dp = least_cost_path(layers, options.weights);
    } else {
      sel.notes.push_back("the alpha pass left an anchor without a cut; alpha stayed at 90°");
    }
    clock.lap("alpha_passes");
  }

  for (std::size_t i = 0; i < layers.size(); ++i) {
    const Candidate& c = layers[i][dp.choice[i]];
    auto cut = recut_candidate(mesh, c, cand.cut);
    assert(cut.ok() && "a candidate's cut can be walked again");
    sel.planes.push_back(c.plane);
    sel.skeleton.push_back(cut->centre);
    sel.cuts.push_back(std::move(cut).value());
  }
  sel.cost = dp.cost;
  sel.cost_by_criterion = dp.cost_by_criterion;
  sel.geodesic = std::move(path).value();
  sel.roi = std::move(roi).value();
  sel.root_at_first = sel.roi.first_side_larger;
  clock.lap("assembly");
  sel.quality = measure_quality(index, sel);
  if (auto one_limb = refuse_if_not_one_limb(sel); !one_limb.ok()) return one_limb.error();
  clock.lap("quality");
  return sel;
}

}  // namespace

}  // namespace sketchbone::selection
