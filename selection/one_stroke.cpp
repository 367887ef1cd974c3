#include "selection/one_stroke.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <tuple>

#include "core/numeric.h"
#include "core/parallel.h"
#include "core/stage_clock.h"
#include "selection/quality.h"

namespace sketchbone::selection {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

struct Angles {
  double alpha = std::numbers::pi / 2, beta = 0;
};

// The (alpha, beta) at which the anchor's plane has normal N (the inverse of plane_normal).
Angles angles_in_frame(const Anchor& a, const Vector3d& normal) {
  const Vector3d& n = a.surface.normal;
  const double beta = std::asin(std::clamp(normal.dot(n), -1.0, 1.0));
  const Vector3d d = normal - normal.dot(n) * n;
  return {std::atan2(d.dot(a.tangent), -d.dot(a.binormal)), beta};
}

// A plane of the iterative optimisers: its angles, the plane and its cut at the anchor.
struct PlaneState {
  Angles angles;
  Plane plane;
  Cut cut;
};

Result<PlaneState> plane_state(const Mesh& mesh, const Anchor& anchor, Angles angles,
                               const CutOptions& cut_options) {
  PlaneState s;
  s.angles = angles;
  s.plane = Plane{anchor.surface.point, plane_normal(anchor, angles.alpha, angles.beta)};
  auto cut = cut_mesh(mesh, s.plane, anchor.surface.face, anchor.surface.point, cut_options);
  if (!cut.ok()) return cut.error();
  s.cut = std::move(cut).value();
  return s;
}

Angles clamp_angles(Angles a, const LocalOptions& o) {
  const double half_pi = std::numbers::pi / 2;
  a.alpha = std::clamp(wrap_angle(a.alpha), half_pi - o.alpha_range_deg * kDeg,
                       half_pi + o.alpha_range_deg * kDeg);
  a.beta = std::clamp(a.beta, -o.beta_range_deg * kDeg, o.beta_range_deg * kDeg);
  return a;
}

// Fraction of the cut's points on the wrong side of a neighbour's plane: behind a
// predecessor's or in front of a successor's (normals point along the stroke).
double fraction_beyond(const Cut& cut, const Plane& neighbour, bool neighbour_is_before) {
  if (cut.polygon.empty()) return 0;
  int beyond = 0;
  for (const auto& p : cut.polygon) {
    const double d = neighbour.signed_distance(p);
    beyond += neighbour_is_before ? d < 0 : d > 0;
  }
  return static_cast<double>(beyond) / static_cast<double>(cut.polygon.size());
}

// What the criteria of seed §4.1 suggest for plane i: the four neighbour-angle criteria,
// the cut-intersection criterion (both angles) and the two natural rotations.
Angles local_suggestion(const std::vector<Anchor>& anchors, const std::vector<PlaneState>& planes,
                        std::size_t i, const LocalOptions& o) {
  const Anchor& a = anchors[i];
  const PlaneState& s = planes[i];
  Angles step{0, 0};
  for (const std::size_t j : {i - 1, i + 1}) {
    if (j >= planes.size()) continue;  // i - 1 wraps around for i = 0
    const Angles nb = angles_in_frame(a, planes[j].plane.normal);
    const double da = wrap_angle(nb.alpha - s.angles.alpha), db = nb.beta - s.angles.beta;
    const double beyond = fraction_beyond(s.cut, planes[j].plane, j < i);
    const double w = o.neighbour_weight + o.intersection_weight * beyond;
    step.alpha += w * da;
    step.beta += w * db;
  }
  // Natural rotations: about the in-plane axis d x n the tilt changes by exactly the turn;
  // about the normal's in-plane part the plane turns in the tangent plane (alpha).
  const Vector3d& n = a.surface.normal;
  const Vector3d d = std::sin(s.angles.alpha) * a.tangent - std::cos(s.angles.alpha) * a.binormal;
  const Vector3d beta_axis = d.cross(n).normalized();
  step.beta += o.natural_weight * natural_rotation(s.plane, s.cut, beta_axis);
  const Vector3d n_in = n - n.dot(s.plane.normal) * s.plane.normal;
  if (n_in.norm() > 1e-9) {
    const Vector3d axis = n_in.normalized();
    const double turn = natural_rotation(s.plane, s.cut, axis);
    const Vector3d turned = Eigen::AngleAxisd(turn, axis) * s.plane.normal;
    step.alpha += o.natural_weight * wrap_angle(angles_in_frame(a, turned).alpha - s.angles.alpha);
  }
  const double cap = o.max_step_deg * kDeg;
  step.alpha = std::clamp(o.gain * step.alpha, -cap, cap);
  step.beta = std::clamp(o.gain * step.beta, -cap, cap);
  return step;
}

// Re-cuts the planes at new angles; a plane whose new cut fails keeps its old one.
void move_planes(const Mesh& mesh, const std::vector<Anchor>& anchors,
                 std::vector<PlaneState>& planes, const std::vector<Angles>& target,
                 const CutOptions& cut_options, unsigned threads) {
  parallel_for(
      planes.size(),
      [&](std::size_t i) {
        auto s = plane_state(mesh, anchors[i], target[i], cut_options);
        if (s.ok()) planes[i] = std::move(s).value();
      },
      threads);
}

void optimise_locally(const Mesh& mesh, const std::vector<Anchor>& anchors,
                      std::vector<PlaneState>& planes, const LocalOptions& o, bool sweeps,
                      const CutOptions& cut_options, unsigned threads) {
  std::vector<Angles> target(planes.size());
  for (int it = 1; it <= o.iterations; ++it) {
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const Angles step = local_suggestion(anchors, planes, i, o);
      target[i] =
          clamp_angles({planes[i].angles.alpha + step.alpha, planes[i].angles.beta + step.beta}, o);
    }
    move_planes(mesh, anchors, planes, target, cut_options, threads);
    if (!sweeps || o.sweep_every <= 0 || it % o.sweep_every != 0) continue;
    // Global sweep (§4.3): a leader's orientation goes to its `reach` successors.
    const std::size_t reach = static_cast<std::size_t>(std::max(o.sweep_reach, 1));
    for (std::size_t i = 1; i < planes.size(); ++i) {
      const std::size_t leader = i - 1 - (i - 1) % reach;
      target[i] = clamp_angles(angles_in_frame(anchors[i], planes[leader].plane.normal), o);
    }
    target[0] = planes[0].angles;
    move_planes(mesh, anchors, planes, target, cut_options, threads);
  }
}

double angle_between(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// Seed §4.3's clustered normals: runs of similar normals along the stroke, singular short
// runs (a bump) replaced from their neighbours, then smoothing within each run only.
std::vector<Vector3d> clustered_normals(const std::vector<Anchor>& anchors,
                                        const ClusterOptions& o) {
  const int n = static_cast<int>(anchors.size());
  std::vector<Vector3d> normals;
  for (const auto& a : anchors) normals.push_back(a.surface.normal);
  auto make_runs = [&](const std::vector<Vector3d>& v) {
    std::vector<int> label(n, 0);
    Vector3d sum = v[0];
    for (int i = 1; i < n; ++i) {
      if (angle_between(v[i], sum) > o.max_angle_deg * kDeg) {
        label[i] = label[i - 1] + 1;
        sum = v[i];
      } else {
        label[i] = label[i - 1];
        sum += v[i];
      }
    }
    return label;
  };
  std::vector<int> label = make_runs(normals);
  // Runs as [begin, end) ranges.
  std::vector<std::pair<int, int>> runs;
  for (int i = 0; i < n; ++i) {
    if (i == 0 || label[i] != label[i - 1]) runs.emplace_back(i, i);
    runs.back().second = i + 1;
  }
  std::vector<Vector3d> fixed = normals;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto [b, e] = runs[r];
    if (e - b >= o.min_size || runs.size() == 1) continue;
    const bool has_prev = r > 0, has_next = r + 1 < runs.size();
    const Vector3d before = has_prev ? normals[b - 1] : normals[e];
    const Vector3d after = has_next ? normals[e] : normals[b - 1];
    // A real bend leaves the normals turned on both sides; a singularity does not.
    if (has_prev && has_next && angle_between(before, after) > o.max_angle_deg * kDeg) continue;
    for (int i = b; i < e; ++i) {
      const double t = static_cast<double>(i - b + 1) / (e - b + 1);
      fixed[i] = ((1 - t) * before + t * after).normalized();
    }
  }
  label = make_runs(fixed);
  std::vector<Vector3d> smooth(n);
  for (int i = 0; i < n; ++i) {
    Vector3d sum = Vector3d::Zero();
    for (int j = std::max(0, i - o.smoothing); j <= std::min(n - 1, i + o.smoothing); ++j)
      if (label[j] == label[i]) sum += fixed[j];
    smooth[i] = sum.normalized();
  }
  return smooth;
}

// The plane perpendicular to the stroke (alpha = 90°) that contains the direction m.
Angles containing(const Anchor& a, const Vector3d& m) {
  return {std::numbers::pi / 2, std::atan2(-a.tangent.dot(m), a.surface.normal.dot(m))};
}

// The median length of the cuts perpendicular to the stroke through the surface normal at
// the anchors (0 when none closes): the scale of the limb under the stroke.
double median_perpendicular_cut(const Mesh& mesh, const std::vector<Anchor>& anchors,
                                const CutOptions& cut_options) {
  std::vector<double> circumference;
  for (const auto& a : anchors) {
    auto s = plane_state(mesh, a, Angles{}, cut_options);
    if (s.ok()) circumference.push_back(s->cut.circumference);
  }
  if (circumference.empty()) return 0;
  std::nth_element(circumference.begin(), circumference.begin() + circumference.size() / 2,
                   circumference.end());
  return circumference[circumference.size() / 2];
}

// A stroke started (or ended) on a larger part than the limb it runs along — drawn from
// the palm along a finger, from the body along a leg — has perpendicular cuts there several
// times the limb's, which drop to the limb's in one step where it leaves the part; a limb
// that only tapers has no such step. The anchors [begin, end) on the limb: the run beyond
// the steepest such step at either end (by `jump` at least, with every cut before it
// `jump` times the median of those after), keeping at least half the anchors.
struct OnTheLimb {
  std::size_t begin = 0, end = 0;
  double ratio_begin = 0, ratio_end = 0;  // how much longer the dropped part's cuts were
};
OnTheLimb anchors_on_the_limb(const Mesh& mesh, const std::vector<Anchor>& anchors,
                              const CutOptions& cut_options, double jump) {
  const std::size_t n = anchors.size();
  OnTheLimb out{0, n};
  if (n < 6) return out;
  std::vector<double> c(n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i)
    if (auto st = plane_state(mesh, anchors[i], Angles{}, cut_options); st.ok())
      c[i] = st->cut.circumference;
  auto median_of = [](std::vector<double> v) {
    std::erase_if(v, [](double x) { return !std::isfinite(x); });
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  // The step at the start of `c` (reversed for the end): the index after it, and the ratio.
  auto step = [&](const std::vector<double>& d) {
    std::pair<std::size_t, double> best{0, 0};
    for (std::size_t i = 1; i <= n / 2; ++i) {
      if (!std::isfinite(d[i - 1]) || !std::isfinite(d[i]) || d[i] <= 0) continue;
      const double ratio = d[i - 1] / d[i];
      if (ratio < jump || ratio <= best.second) continue;
      const double limb = median_of(std::vector<double>(d.begin() + i, d.end()));
      bool larger = limb > 0;
      for (std::size_t k = 0; k < i && larger; ++k)
        larger = std::isfinite(d[k]) && d[k] >= jump * limb;
      if (larger) best = {i, ratio};
    }
    return best;
  };
  const auto [b, rb] = step(c);
  std::vector<double> reversed(c.rbegin(), c.rend());
  const auto [e, re] = step(reversed);
  if (n - b - e < std::max<std::size_t>(3, n / 2)) return out;
  return {b, n - e, rb, re};
}

// The radius of the limb under the stroke (from its median perpendicular cut; 0 when none
// closes).
double limb_radius_under(const Mesh& mesh, const std::vector<Vector3d>& points,
                         const std::vector<FaceHandle>& faces, const CutOptions& cut_options) {
  std::vector<Anchor> probe = anchors_along(mesh, points, faces, 9);
  probe = std::vector<Anchor>(probe.begin() + 1, probe.end() - 1);
  return median_perpendicular_cut(mesh, probe, cut_options) / (2 * std::numbers::pi);
}

// Anchors a third of the limb's radius apart, 8 to 128.
int automatic_anchor_count(const SurfaceStroke& stroke, double radius) {
  if (radius <= 0) return 32;
  const double spacing = std::max(radius / 3, 1e-12);
  return clamped_round(stroke.length / spacing + 1, 8, 128);
}

// Planes, cuts, skeleton and ROI of a selection from its planes' cuts.
Status assemble(const Mesh& mesh, std::vector<Plane> planes, std::vector<Cut> cuts,
                Selection& sel) {
  auto roi = region_between_cuts(mesh, cuts.front(), cuts.back());
  if (!roi.ok()) return roi.error();
  sel.planes = std::move(planes);
  sel.skeleton.clear();
  for (const auto& c : cuts) sel.skeleton.push_back(c.centre);
  sel.cuts = std::move(cuts);
  sel.roi = std::move(roi).value();
  sel.root_at_first = sel.roi.first_side_larger;
  return ok_status();
}

Status assemble_interpretation(const Mesh& mesh, const Interpretation& interpretation,
                               const CutOptions& cut_options, Selection& sel) {
  std::vector<Plane> planes;
  std::vector<Cut> cuts;
  for (const auto& c : interpretation.planes) {
    auto cut = recut_candidate(mesh, c, cut_options);
    if (!cut.ok()) return cut.error();
    planes.push_back(c.plane);
    cuts.push_back(std::move(cut).value());
  }
  if (auto ok = assemble(mesh, std::move(planes), std::move(cuts), sel); !ok.ok()) return ok;
  sel.cost = interpretation.cost;
  sel.cost_by_criterion = interpretation.cost_by_criterion;
  return ok_status();
}

std::vector<double> angle_range(double centre, double span, double step) {
  std::vector<double> out;
  const int k = static_cast<int>(std::floor(span / step + 1e-9));
  for (int i = -k; i <= k; ++i) out.push_back(centre + i * step);
  return out;
}

// Candidate layers at the anchors over the given angles (per anchor); sizes are relative
// to the shortest cut at the anchor, in this pass or one before (`shortest`).
std::vector<std::vector<Candidate>> candidate_layers(
    const Mesh& mesh, const std::vector<Anchor>& anchors,
    const std::function<std::pair<std::vector<double>, std::vector<double>>(std::size_t)>& grid,
    const CandidateOptions& cand, const OneStrokeOptions& options, std::vector<double>* shortest) {
  std::vector<std::vector<Candidate>> layers(anchors.size());
  const bool given = !shortest->empty();
  if (!given) shortest->assign(anchors.size(), 0);
  parallel_for(
      anchors.size(),
      [&](std::size_t i) {
        const auto [alphas, betas] = grid(i);
        auto layer = candidates_over(mesh, anchors[i], alphas, betas, cand);
        double p_min = std::numeric_limits<double>::infinity();
        for (const auto& c : layer) p_min = std::min(p_min, c.cut.circumference);
        if (given) p_min = std::min(p_min, (*shortest)[i]);
        (*shortest)[i] = p_min;
        for (auto& c : layer) c.relative_size = p_min > 0 ? c.cut.circumference / p_min - 1 : 0;
        if (options.prune) prune_candidates(layer);
        layers[i] = std::move(layer);
      },
      options.threads);
  return layers;
}

}  // namespace

Result<OneStrokeMethod> parse_one_stroke_method(const std::string& name) {
  if (name == "normals") return OneStrokeMethod::kNormals;
  if (name == "local") return OneStrokeMethod::kLocal;
  if (name == "sweep") return OneStrokeMethod::kSweep;
  if (name == "cluster") return OneStrokeMethod::kCluster;
  if (name == "dp") return OneStrokeMethod::kDp;
  return make_error("invalid_method", "there is no one-stroke method '" + name +
                                          "': use normals, local, sweep, cluster or dp");
}

std::string method_name(OneStrokeMethod method) {
  switch (method) {
    case OneStrokeMethod::kNormals:
      return "normals";
    case OneStrokeMethod::kLocal:
      return "local";
    case OneStrokeMethod::kSweep:
      return "sweep";
    case OneStrokeMethod::kCluster:
      return "cluster";
    case OneStrokeMethod::kDp:
      return "dp";
  }
  return "dp";
}

Result<JointAlphaBeta> parse_alpha_mode(const std::string& name) {
  if (name == "fixed") return JointAlphaBeta::kNone;
  if (name == "alternate") return JointAlphaBeta::kAlternate;
  if (name == "grid") return JointAlphaBeta::kGrid;
  return make_error("invalid_step",
                    "alpha must be \"fixed\", \"alternate\" or \"grid\", not \"" + name + "\"");
}

std::string alpha_mode_name(JointAlphaBeta mode) {
  switch (mode) {
    case JointAlphaBeta::kNone:
      return "fixed";
    case JointAlphaBeta::kAlternate:
      return "alternate";
    case JointAlphaBeta::kGrid:
      return "grid";
  }
  return "alternate";
}

std::string mode_name(SelectionMode mode) {
  return mode == SelectionMode::kOneStroke ? "one_stroke" : "two_strokes";
}

std::vector<std::string> one_stroke_method_names() {
  return {"normals", "local", "sweep", "cluster", "dp"};
}

Status check_stroke_shape(const ScreenStroke& stroke, double scale_px) {
  for (const auto& p : stroke)
    if (!p.allFinite()) return ok_status();  // project_stroke names it
  if (stroke.empty() || !(scale_px > 0)) return ok_status();
  // Jitter below the scale is averaged away first: each sample becomes the mean of its
  // neighbours along the stroke within `scale_px` of it (at most kWindow each way, so a
  // stroke of a million samples on one pixel costs what a short one does). Then the
  // stroke is resampled by distance, not by arc length (a jittery stroke's arc length
  // grows with its jitter), and smoothed lightly, so that what is left is the drawn shape.
  constexpr std::size_t kWindow = 64;
  const std::size_t n = stroke.size();
  std::vector<Vector2d> mean(n);
  for (std::size_t i = 0; i < n; ++i) {
    Vector2d sum = stroke[i];
    int count = 1;
    auto near = [&](std::size_t j) { return (stroke[j] - stroke[i]).norm() <= scale_px; };
    for (std::size_t j = i; j > 0 && i - j < kWindow && near(j - 1); --j, ++count)
      sum += stroke[j - 1];
    for (std::size_t j = i + 1; j < n && j - i <= kWindow && near(j); ++j, ++count)
      sum += stroke[j];
    mean[i] = sum / count;
  }
  // The shape's samples are at least `step` apart; a stroke of more than kMaxShape of them
  // is looked at more coarsely, which keeps the loop test below bounded.
  constexpr std::size_t kMaxShape = 4096;
  double arc = 0;
  for (std::size_t i = 1; i < n; ++i) arc += (mean[i] - mean[i - 1]).norm();
  const double step = std::max(scale_px, arc / kMaxShape);
  std::vector<Vector2d> q{mean.front()};
  for (std::size_t i = 1; i < n; ++i)
    if ((mean[i] - q.back()).norm() >= step) q.push_back(mean[i]);
  if ((q.back() - mean.back()).norm() > 0.25 * step) q.push_back(mean.back());
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Vector2d> r = q;
    for (std::size_t i = 1; i + 1 < q.size(); ++i)
      r[i] = 0.25 * q[i - 1] + 0.5 * q[i] + 0.25 * q[i + 1];
    q = std::move(r);
  }
  const std::size_t m = q.size();
  if (m < 4) return ok_status();
  for (std::size_t i = 1; i + 2 < m; ++i) {
    const Vector2d d0 = (q[i] - q[i - 1]).normalized(), d1 = (q[i + 2] - q[i + 1]).normalized();
    if (d0.dot(d1) < -0.5) {
      return make_error("stroke_reverses", "the stroke turns back on itself near pixel (" +
                                               std::to_string(static_cast<int>(q[i].x())) + ", " +
                                               std::to_string(static_cast<int>(q[i].y())) +
                                               "): draw it in one direction along the limb");
    }
  }
  // Segments that cross: only those whose extents along the stroke's longer axis overlap
  // can, so the segments are swept in order of where they begin along it (a sort, then few
  // comparisons for a drawn stroke; at most kMaxShape² for any).
  auto cross = [](const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  Eigen::AlignedBox2d box;
  for (const auto& p : q) box.extend(p);
  const int axis = box.sizes().x() >= box.sizes().y() ? 0 : 1;
  std::vector<std::size_t> order(m - 1);
  for (std::size_t i = 0; i + 1 < m; ++i) order[i] = i;
  auto left = [&](std::size_t i) { return std::min(q[i][axis], q[i + 1][axis]); };
  auto right = [&](std::size_t i) { return std::max(q[i][axis], q[i + 1][axis]); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return left(a) < left(b) || (left(a) == left(b) && a < b);
  });
  for (std::size_t a = 0; a < order.size(); ++a) {
    const std::size_t i = order[a];
    for (std::size_t b = a + 1; b < order.size() && left(order[b]) <= right(i); ++b) {
      const std::size_t j = order[b];
      if (j + 1 == i || i + 1 == j || i == j) continue;  // neighbours share a corner
      const std::size_t lo = std::min(i, j), hi = std::max(i, j);
      const Vector2d r = q[lo + 1] - q[lo], s = q[hi + 1] - q[hi], pq = q[hi] - q[lo];
      const double den = cross(r, s);
      if (std::abs(den) < 1e-12) continue;
      const double t = cross(pq, s) / den, u = cross(pq, r) / den;
      if (t > 0 && t < 1 && u > 0 && u < 1) {
        return make_error("stroke_has_loop", "the stroke crosses itself near pixel (" +
                                                 std::to_string(static_cast<int>(q[lo].x())) +
                                                 ", " +
                                                 std::to_string(static_cast<int>(q[lo].y())) +
                                                 "): draw it again without a loop");
      }
    }
  }
  return ok_status();
}

Result<Selection> select_one_stroke(const MeshIndex& index, const Camera& camera,
                                    const ScreenStroke& stroke, const OneStrokeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto surface = project_stroke(index, camera, stroke, options.stroke);
  if (!surface.ok()) return surface.error();
  if (auto ok = check_stroke_shape(stroke); !ok.ok()) return ok.error();
  const double projection_ms = ms_since(t0);
  auto sel = select_one_stroke(index, *surface, options);
  if (!sel.ok()) return sel;
  sel->timings_ms.insert(sel->timings_ms.begin(), {"projection", projection_ms});
  if (surface->cut_samples > 0)
    sel->warnings.push_back("part of the stroke left the limb's surface and was ignored");
  return sel;
}

namespace {
Result<Selection> select_along(const MeshIndex& index, const SurfaceStroke& stroke,
                               const OneStrokeOptions& options);
}  // namespace

Result<Selection> select_one_stroke(const MeshIndex& index, const SurfaceStroke& stroke,
                                    const OneStrokeOptions& options) {
  auto sel = select_along(index, stroke, options);
  if (sel.ok()) sel->quality = measure_quality(index, *sel);
  return sel;
}

namespace {

Result<Selection> select_along(const MeshIndex& index, const SurfaceStroke& stroke,
                               const OneStrokeOptions& options) {
  const Mesh& mesh = *index.mesh;
  if (auto w = validate_weights(options.weights); !w.ok()) return w.error();
  Selection sel;
  sel.mode = SelectionMode::kOneStroke;
  sel.method = options.method;
  StageClock clock(&sel.timings_ms);
  std::vector<Vector3d> points;
  std::vector<FaceHandle> faces;
  for (const auto& p : stroke.points) points.push_back(p.point);
  for (std::size_t i = 0; i + 1 < stroke.points.size(); ++i) faces.push_back(stroke.points[i].face);
  sel.surface_strokes.push_back(points);
  if (points.size() < 2 || stroke.length <= 0)
    return make_error("stroke_too_short", "the stroke is too short: draw it along the limb");

  // No cut of a limb is longer than twice the whole mesh's diagonal.
  CutOptions cut_options = options.candidates.cut;
  if (cut_options.max_circumference <= 0) cut_options.max_circumference = 2 * index.diagonal;
  // Long enough for its cuts to tell the limb's direction: a stroke along the limb at
  // least half as long as the limb is thick (on a coarse mesh a stubby leg is only a few
  // edges long: the mesh's edges alone do not say).
  const double radius = limb_radius_under(mesh, points, faces, cut_options);
  if (radius > 0 && stroke.length < 0.5 * radius) {
    char text[160];
    std::snprintf(text, sizeof text, "%.4g units along a limb %.4g thick; at least %.4g needed",
                  stroke.length, 2 * radius, 0.5 * radius);
    return make_error("stroke_too_short", std::string("the stroke is too short (") + text +
                                              "): draw it along the limb, from where it joins "
                                              "the body toward its end");
  }
  const int count = options.anchors > 0 ? std::max(options.anchors, 3)
                                        : automatic_anchor_count(stroke, radius);
  std::vector<Anchor> anchors = anchors_along(mesh, points, faces, count);
  if (options.larger_part_jump > 0) {
    const OnTheLimb on = anchors_on_the_limb(mesh, anchors, cut_options, options.larger_part_jump);
    for (const auto& [dropped, ratio, where] :
         {std::tuple{on.begin, on.ratio_begin, "began"},
          std::tuple{anchors.size() - on.end, on.ratio_end, "ended"}}) {
      if (dropped == 0) continue;
      char text[240];
      std::snprintf(text, sizeof text,
                    "the stroke %s on a part %.1f times as thick as the limb (a palm, a body): "
                    "the limb was taken from where it leaves that part (%zu of %zu anchors "
                    "dropped)",
                    where, ratio, dropped, anchors.size());
      sel.notes.emplace_back(text);
    }
    anchors = std::vector<Anchor>(anchors.begin() + static_cast<std::ptrdiff_t>(on.begin),
                                  anchors.begin() + static_cast<std::ptrdiff_t>(on.end));
  }
  for (std::size_t i = 1; i < anchors.size(); ++i) {
    if (anchors[i].tangent.dot(anchors[i - 1].tangent) < -0.5) {
      return make_error("stroke_reverses",
                        "the stroke turns back on itself on the surface: draw it in one "
                        "direction along the limb");
    }
  }
  clock.lap("anchors");

  if (options.method != OneStrokeMethod::kDp) {
    // Initial planes: through the surface normals (§4), or the clustered ones (§4.3).
    std::vector<Angles> start(anchors.size());
    if (options.method == OneStrokeMethod::kCluster) {
      const auto normals = clustered_normals(anchors, options.cluster);
      for (std::size_t i = 0; i < anchors.size(); ++i)
        start[i] = clamp_angles(containing(anchors[i], normals[i]), options.local);
    }
    std::vector<PlaneState> planes(anchors.size());
    for (std::size_t i = 0; i < anchors.size(); ++i) {
      auto s = plane_state(mesh, anchors[i], start[i], cut_options);
      if (!s.ok()) {
        return make_error(s.error().code, "the plane at anchor " + std::to_string(i) +
                                              " does not cut the limb: " + s.error().message);
      }
      planes[i] = std::move(s).value();
    }
    clock.lap("cuts");
    if (options.method != OneStrokeMethod::kNormals) {
      optimise_locally(mesh, anchors, planes, options.local,
                       options.method == OneStrokeMethod::kSweep, cut_options, options.threads);
    }
    clock.lap("optimisation");
    std::vector<Plane> ps;
    std::vector<Cut> cuts;
    for (auto& s : planes) {
      ps.push_back(s.plane);
      cuts.push_back(std::move(s.cut));
    }
    if (auto ok = assemble(mesh, std::move(ps), std::move(cuts), sel); !ok.ok()) return ok.error();
    clock.lap("roi");
    return sel;
  }

  // Dynamic programming over candidate tilts (§4.5), alpha joining as asked.
  // Candidate cuts are at most max_cut_growth times the limb's scale under the stroke: the
  // long cuts along the limb give up early, and a small feature under the stroke (a bump)
  // does not shrink the bound below the limb's own cross-section.
  CandidateOptions cand = options.candidates;
  cand.cut = cut_options;
  if (const double scale = median_perpendicular_cut(mesh, anchors, cut_options); scale > 0)
    cand.cut.max_circumference =
        std::min(cut_options.max_circumference, options.max_cut_growth * scale);
  const double half_pi = std::numbers::pi / 2;
  const std::vector<double> betas = candidate_betas(cand);
  const auto grid_alphas =
      angle_range(half_pi, options.alpha_span_deg * kDeg, options.grid_alpha_step_deg * kDeg);
  const std::size_t per_anchor =
      betas.size() * (options.joint == JointAlphaBeta::kGrid ? grid_alphas.size() : 1);
  if (anchors.size() * per_anchor > static_cast<std::size_t>(options.max_candidate_cuts)) {
    const std::size_t most = options.max_candidate_cuts / std::max<std::size_t>(per_anchor, 1);
    return make_error("invalid_step",
                      std::to_string(anchors.size()) + " anchors of " + std::to_string(per_anchor) +
                          " candidate planes each are more cuts than " +
                          std::to_string(options.max_candidate_cuts) + ": use at most " +
                          std::to_string(most) + " anchors, or alpha \"alternate\"");
  }
  std::vector<double> shortest;
  std::vector<std::vector<Candidate>> layers;
  if (options.joint == JointAlphaBeta::kGrid) {
    const auto& alphas = grid_alphas;
    layers = candidate_layers(
        mesh, anchors, [&](std::size_t) { return std::make_pair(alphas, betas); }, cand, options,
        &shortest);
  } else {
    layers = candidate_layers(
        mesh, anchors, [&](std::size_t) { return std::make_pair(std::vector{half_pi}, betas); },
        cand, options, &shortest);
  }
  // Anchors without a candidate are left out; the ends stay where the stroke puts them
  // as long as they have one.
  std::vector<Anchor> kept_anchors;
  std::vector<std::vector<Candidate>> kept_layers;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    if (layers[i].empty()) continue;
    kept_anchors.push_back(anchors[i]);
    kept_layers.push_back(std::move(layers[i]));
  }
  if (kept_layers.size() < 2)
    return make_error("no_cut", "no plane along the stroke cuts the mesh in a closed loop");
  if (kept_layers.size() < anchors.size()) {
    sel.warnings.push_back(std::to_string(anchors.size() - kept_layers.size()) +
                           " anchors had no usable cut and were skipped");
  }
  {
    std::vector<double> kept_shortest;
    for (std::size_t i = 0; i < shortest.size(); ++i)
      if (std::isfinite(shortest[i])) kept_shortest.push_back(shortest[i]);
    shortest = std::move(kept_shortest);
  }
  clock.lap("cuts");
  if (options.joint == JointAlphaBeta::kAlternate) {
    // Alternating passes (§4.6): alpha with beta kept, then beta with the new alpha.
    const DpResult beta_pass = least_cost_path(kept_layers, options.weights);
    const auto alphas =
        angle_range(half_pi, options.alpha_span_deg * kDeg, options.alpha_step_deg * kDeg);
    std::vector<double> chosen_beta, chosen_alpha;
    for (std::size_t i = 0; i < kept_layers.size(); ++i)
      chosen_beta.push_back(kept_layers[i][beta_pass.choice[i]].beta);
    auto alpha_layers = candidate_layers(
        mesh, kept_anchors,
        [&](std::size_t i) { return std::make_pair(alphas, std::vector{chosen_beta[i]}); }, cand,
        options, &shortest);
    bool complete = std::none_of(alpha_layers.begin(), alpha_layers.end(),
                                 [](const auto& l) { return l.empty(); });
    if (complete) {
      const DpResult alpha_pass = least_cost_path(alpha_layers, options.weights);
      for (std::size_t i = 0; i < alpha_layers.size(); ++i)
        chosen_alpha.push_back(alpha_layers[i][alpha_pass.choice[i]].alpha);
      auto final_layers = candidate_layers(
          mesh, kept_anchors,
          [&](std::size_t i) { return std::make_pair(std::vector{chosen_alpha[i]}, betas); }, cand,
          options, &shortest);
      complete = std::none_of(final_layers.begin(), final_layers.end(),
                              [](const auto& l) { return l.empty(); });
      if (complete) kept_layers = std::move(final_layers);
    }
    if (!complete)
      sel.warnings.push_back("the alpha pass left an anchor without a cut; alpha stayed at 90°");
    clock.lap("alpha_passes");
  }

  // Interpretations (§4.6): in order of cost, each genuinely different from those before,
  // each with a region of interest.
  std::vector<std::vector<int>> accepted;
  const std::size_t n = kept_layers.size();
  auto differs = [&](const std::vector<int>& a, const std::vector<int>& b) {
    std::size_t differing = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Candidate& ca = kept_layers[i][a[i]];
      const Candidate& cb = kept_layers[i][b[i]];
      const double larger =
          std::max(ca.cut.circumference, cb.cut.circumference) / (2 * std::numbers::pi);
      if (angle_between(ca.plane.normal, cb.plane.normal) > options.distinct_angle_deg * kDeg ||
          (ca.cut.centroid - cb.cut.centroid).norm() > options.distinct_offset * larger)
        ++differing;
    }
    return differing >= std::max<std::size_t>(
                            2, static_cast<std::size_t>(std::ceil(options.distinct_fraction * n)));
  };
  int without_region = 0;
  auto accept = [&](const std::vector<int>& choice) {
    for (const auto& other : accepted)
      if (!differs(choice, other)) return false;
    auto first = recut_candidate(mesh, kept_layers.front()[choice.front()], cand.cut);
    auto last = recut_candidate(mesh, kept_layers.back()[choice.back()], cand.cut);
    if (!first.ok() || !last.ok() || !region_between_cuts(mesh, *first, *last).ok()) {
      ++without_region;
      return false;
    }
    accepted.push_back(choice);
    return true;
  };
  const auto paths = alternative_paths(kept_layers, options.weights, accept,
                                       std::max(options.max_interpretations, 1));
  clock.lap("optimisation");
  if (paths.empty()) {
    return make_error("region_not_separated",
                      "no arrangement of planes along the stroke separates a region of the mesh: "
                      "draw the stroke along a limb, from where it joins the body toward its end");
  }
  auto alternatives = std::make_shared<std::vector<Interpretation>>();
  for (const auto& p : paths) {
    Interpretation interp;
    for (std::size_t i = 0; i < n; ++i) interp.planes.push_back(kept_layers[i][p.choice[i]]);
    interp.cost = p.cost;
    interp.cost_by_criterion = p.cost_by_criterion;
    alternatives->push_back(std::move(interp));
  }
  const DpResult best = least_cost_path(kept_layers, options.weights);
  if (paths.front().cost > best.cost + 1e-9 * std::max(1.0, std::abs(best.cost))) {
    sel.warnings.push_back(
        "the least-cost planes did not separate a region; the most likely arrangement that "
        "does was taken");
  }
  sel.interpretations = static_cast<int>(alternatives->size());
  sel.alternatives = alternatives;
  sel.alternative_cuts = cand.cut;
  if (auto ok = assemble_interpretation(mesh, alternatives->front(), cand.cut, sel); !ok.ok())
    return ok.error();
  clock.lap("assembly");
  return sel;
}

}  // namespace

Result<Selection> interpretation_of(const MeshIndex& index, const Selection& selection, int k) {
  const int available = selection.alternatives ? static_cast<int>(selection.alternatives->size())
                                               : selection.interpretations;
  if (k < 0 || k >= available) {
    return make_error("no_such_interpretation", "interpretation " + std::to_string(k) +
                                                    " does not exist: this selection has " +
                                                    std::to_string(available));
  }
  if (!selection.alternatives || k == selection.interpretation) {
    Selection same = selection;
    same.interpretation = k;
    return same;
  }
  Selection sel = selection;
  sel.interpretation = k;
  sel.timings_ms.clear();
  StageClock clock(&sel.timings_ms);
  if (auto ok = assemble_interpretation(*index.mesh, (*selection.alternatives)[k],
                                        selection.alternative_cuts, sel);
      !ok.ok())
    return ok.error();
  clock.lap("assembly");
  sel.quality = measure_quality(index, sel);
  return sel;
}

}  // namespace sketchbone::selection
