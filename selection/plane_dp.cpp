#include "selection/plane_dp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

constexpr double kDeg = std::numbers::pi / 180;

double relative_difference(double a, double b) {
  const double m = std::max(std::abs(a), std::abs(b));
  return m > 0 ? std::abs(a - b) / m : 0;
}

class NaturalCriterion final : public UnaryCriterion {
 public:
  std::string name() const override { return "natural"; }
  double cost(const Candidate& c) const override { return std::abs(c.natural); }
};

class AngleCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "angle"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    return std::acos(std::clamp(a.plane.normal.dot(b.plane.normal), -1.0, 1.0));
  }
};

class CircumferenceCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "circumference"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    return relative_difference(a.cut.circumference, b.cut.circumference);
  }
};

class AreaCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "area"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    return relative_difference(a.cut.area, b.cut.area);
  }
};

class FormFactorCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "form_factor"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    return std::abs(a.cut.form_factor - b.cut.form_factor);
  }
};

// Cuts of neighbouring planes should not cross: a's cut lies behind b's plane and b's cut
// in front of a's (normals point along the stroke).
class IntersectionCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "intersection"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    if (a.samples.empty() || b.samples.empty()) return 0;
    int beyond = 0;
    for (const auto& p : a.samples) beyond += b.plane.signed_distance(p) > 0;
    for (const auto& p : b.samples) beyond += a.plane.signed_distance(p) < 0;
    return static_cast<double>(beyond) / static_cast<double>(a.samples.size() + b.samples.size());
  }
};

}  // namespace

std::unique_ptr<UnaryCriterion> make_unary_criterion(const std::string& name) {
  if (name == "natural") return std::make_unique<NaturalCriterion>();
  return nullptr;
}

std::unique_ptr<PairCriterion> make_pair_criterion(const std::string& name) {
  if (name == "angle") return std::make_unique<AngleCriterion>();
  if (name == "circumference") return std::make_unique<CircumferenceCriterion>();
  if (name == "area") return std::make_unique<AreaCriterion>();
  if (name == "form_factor") return std::make_unique<FormFactorCriterion>();
  if (name == "intersection") return std::make_unique<IntersectionCriterion>();
  return nullptr;
}

std::vector<std::string> criterion_names() {
  return {"natural", "angle", "circumference", "area", "form_factor", "intersection"};
}

Weights default_weights() {
  return {{"natural", 0.5}, {"angle", 1.0},       {"circumference", 1.0},
          {"area", 0.5},    {"form_factor", 0.5}, {"intersection", 1.0}};
}

Status validate_weights(const Weights& weights) {
  const auto names = criterion_names();
  for (const auto& [name, w] : weights) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      return make_error("invalid_weights", "there is no criterion '" + name + "': use " + list);
    }
    if (!std::isfinite(w) || w < 0)
      return make_error("invalid_weights", "the weight of '" + name + "' must be a number >= 0");
  }
  return ok_status();
}

double natural_rotation(const Plane& plane, const Cut& cut, const Vector3d& axis) {
  const Vector3d& n = plane.normal;
  const Vector3d an = axis.cross(n);
  double sum = 0, wsum = 0;
  for (std::size_t i = 0; i < cut.segment_normals.size(); ++i) {
    const Vector3d& m = cut.segment_normals[i];
    const Vector3d m_perp = m - m.dot(axis) * axis;  // the part a turn about axis can reach
    // The turn delta about axis after which the plane contains m: n(delta) . m = 0.
    double delta = std::atan2(-n.dot(m), an.dot(m));
    if (delta > std::numbers::pi / 2) delta -= std::numbers::pi;
    if (delta <= -std::numbers::pi / 2) delta += std::numbers::pi;
    // Large suggested turns come from normals nearly along the axis: trust them less.
    const double w = cut.segment_lengths[i] * m_perp.norm() * std::cos(delta) * std::cos(delta);
    sum += w * delta;
    wsum += w;
  }
  return wsum > 0 ? sum / wsum : 0;
}

Candidate make_candidate(const Anchor& anchor, double alpha, double beta, const Plane& plane,
                         Cut cut, int samples) {
  Candidate c;
  c.alpha = alpha;
  c.beta = beta;
  c.plane = plane;
  c.anchor_face = anchor.surface.face;
  c.anchor_point = anchor.surface.point;
  c.cut = std::move(cut);
  c.natural = natural_rotation(c.plane, c.cut, anchor.binormal);
  const std::size_t n = c.cut.polygon.size();
  const int k = std::min<int>(samples, static_cast<int>(n));
  for (int i = 0; i < k; ++i) c.samples.push_back(c.cut.polygon[i * n / k]);
  return c;
}

std::vector<Candidate> candidates_at(const Mesh& mesh, const Anchor& anchor,
                                     const CandidateOptions& options) {
  std::vector<Candidate> out;
  const double alpha = options.alpha_deg * kDeg;
  const int steps = static_cast<int>(
      std::floor((options.beta_max_deg - options.beta_min_deg) / options.beta_step_deg + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double beta = (options.beta_min_deg + i * options.beta_step_deg) * kDeg;
    const Plane plane{anchor.surface.point, plane_normal(anchor, alpha, beta)};
    auto cut = cut_mesh(mesh, plane, anchor.surface.face, anchor.surface.point, options.cut);
    if (!cut.ok()) continue;
    Candidate c =
        make_candidate(anchor, alpha, beta, plane, std::move(cut).value(), options.samples);
    if (!options.keep_polygons) {
      // Descriptors, natural rotation and samples are all the criteria need.
      for (auto* v : {&c.cut.polygon, &c.cut.point_normals, &c.cut.segment_normals})
        std::vector<Eigen::Vector3d>().swap(*v);
      std::vector<HalfedgeHandle>().swap(c.cut.crossed);
      std::vector<double>().swap(c.cut.segment_lengths);
    }
    out.push_back(std::move(c));
  }
  return out;
}

Result<Cut> recut_candidate(const Mesh& mesh, const Candidate& candidate,
                            const CutOptions& options) {
  if (!candidate.cut.polygon.empty()) return candidate.cut;
  return cut_mesh(mesh, candidate.plane, candidate.anchor_face, candidate.anchor_point, options);
}

DpResult least_cost_path(const std::vector<std::vector<Candidate>>& layers,
                         const Weights& weights) {
  std::vector<std::pair<double, std::unique_ptr<UnaryCriterion>>> unary;
  std::vector<std::pair<double, std::unique_ptr<PairCriterion>>> pair;
  for (const auto& [name, w] : weights) {
    if (w <= 0) continue;
    if (auto u = make_unary_criterion(name)) unary.emplace_back(w, std::move(u));
    if (auto p = make_pair_criterion(name)) pair.emplace_back(w, std::move(p));
  }
  auto unary_cost = [&](const Candidate& c) {
    double s = 0;
    for (const auto& [w, crit] : unary) s += w * crit->cost(c);
    return s;
  };
  auto pair_cost = [&](const Candidate& a, const Candidate& b) {
    double s = 0;
    for (const auto& [w, crit] : pair) s += w * crit->cost(a, b);
    return s;
  };
  const std::size_t n = layers.size();
  DpResult result;
  if (n == 0) return result;
  std::vector<std::vector<double>> best(n);
  std::vector<std::vector<int>> from(n);
  best[0].resize(layers[0].size());
  from[0].assign(layers[0].size(), -1);
  for (std::size_t j = 0; j < layers[0].size(); ++j) best[0][j] = unary_cost(layers[0][j]);
  for (std::size_t i = 1; i < n; ++i) {
    const auto& prev = layers[i - 1];
    const auto& cur = layers[i];
    assert(!cur.empty() && "every layer needs a candidate");
    best[i].assign(cur.size(), std::numeric_limits<double>::infinity());
    from[i].assign(cur.size(), -1);
    for (std::size_t q = 0; q < cur.size(); ++q) {
      const double u = unary_cost(cur[q]);
      for (std::size_t p = 0; p < prev.size(); ++p) {
        const double c = best[i - 1][p] + pair_cost(prev[p], cur[q]) + u;
        if (c < best[i][q]) {
          best[i][q] = c;
          from[i][q] = static_cast<int>(p);
        }
      }
    }
  }
  const auto last = std::min_element(best[n - 1].begin(), best[n - 1].end());
  result.cost = *last;
  result.choice.assign(n, 0);
  result.choice[n - 1] = static_cast<int>(last - best[n - 1].begin());
  for (std::size_t i = n - 1; i > 0; --i) result.choice[i - 1] = from[i][result.choice[i]];
  // Per-criterion totals along the chosen path, for the report and the viewer's panel.
  for (std::size_t i = 0; i < n; ++i) {
    const Candidate& c = layers[i][result.choice[i]];
    for (const auto& [w, crit] : unary) result.cost_by_criterion[crit->name()] += w * crit->cost(c);
    if (i == 0) continue;
    const Candidate& a = layers[i - 1][result.choice[i - 1]];
    for (const auto& [w, crit] : pair)
      result.cost_by_criterion[crit->name()] += w * crit->cost(a, c);
  }
  return result;
}

}  // namespace sketchbone::selection
