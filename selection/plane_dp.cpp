#include "selection/plane_dp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/numeric.h"

namespace sketchbone::selection {

using Eigen::Vector3d;

namespace {

double relative_difference(double a, double b) {
  const double m = std::max(std::abs(a), std::abs(b));
  return m > 0 ? std::abs(a - b) / m : 0;
}

class NaturalCriterion final : public UnaryCriterion {
 public:
  std::string name() const override { return "natural"; }
  double cost(const Candidate& c) const override { return std::abs(c.natural); }
};

class SizeCriterion final : public UnaryCriterion {
 public:
  std::string name() const override { return "size"; }
  double cost(const Candidate& c) const override { return c.relative_size; }
};

class OrthogonalityCriterion final : public PairCriterion {
 public:
  std::string name() const override { return "orthogonality"; }
  double cost(const Candidate& a, const Candidate& b) const override {
    const Vector3d d = b.cut.centroid - a.cut.centroid;
    const double len = d.norm();
    if (len <= 0) return 0;
    const Vector3d m = a.plane.normal + b.plane.normal;
    const double mn = m.norm();
    if (mn <= 0) return std::numbers::pi / 2;
    return std::acos(std::clamp(d.dot(m) / (len * mn), -1.0, 1.0));
  }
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
  if (name == "size") return std::make_unique<SizeCriterion>();
  return nullptr;
}

std::unique_ptr<PairCriterion> make_pair_criterion(const std::string& name) {
  if (name == "angle") return std::make_unique<AngleCriterion>();
  if (name == "circumference") return std::make_unique<CircumferenceCriterion>();
  if (name == "area") return std::make_unique<AreaCriterion>();
  if (name == "form_factor") return std::make_unique<FormFactorCriterion>();
  if (name == "intersection") return std::make_unique<IntersectionCriterion>();
  if (name == "orthogonality") return std::make_unique<OrthogonalityCriterion>();
  return nullptr;
}

std::vector<std::string> criterion_names() {
  return {"natural", "size",        "angle",        "circumference",
          "area",    "form_factor", "intersection", "orthogonality"};
}

Weights default_weights() {
  return {{"natural", 0.5}, {"size", 0.0},        {"angle", 1.0},        {"circumference", 1.0},
          {"area", 0.5},    {"form_factor", 0.5}, {"intersection", 1.0}, {"orthogonality", 1.0}};
}

Status validate_weights(const Weights& weights) {
  const auto names = criterion_names();
  for (const auto& [name, w] : weights) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      return make_error("invalid_weights", "there is no criterion '" + name + "': use " + list);
    }
    if (!std::isfinite(w) || w < 0 || w > kMaxWeight)
      return make_error("invalid_weights",
                        "the weight of '" + name + "' must be a number from 0 to 1e6");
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

std::vector<double> candidate_betas(const CandidateOptions& options) {
  std::vector<double> betas;
  const int steps = static_cast<int>(
      std::floor((options.beta_max_deg - options.beta_min_deg) / options.beta_step_deg + 1e-9));
  for (int i = 0; i <= steps; ++i)
    betas.push_back((options.beta_min_deg + i * options.beta_step_deg) * kDeg);
  return betas;
}

void set_relative_sizes(std::vector<Candidate>& candidates) {
  double shortest = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) shortest = std::min(shortest, c.cut.circumference);
  for (auto& c : candidates)
    c.relative_size = shortest > 0 ? (c.cut.circumference - shortest) / shortest : 0;
}

std::vector<Candidate> candidates_over(const Mesh& mesh, const Anchor& anchor,
                                       const std::vector<double>& alphas,
                                       const std::vector<double>& betas,
                                       const CandidateOptions& options) {
  std::vector<Candidate> out;
  for (const double alpha : alphas) {
    for (const double beta : betas) {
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
  }
  set_relative_sizes(out);
  return out;
}

std::vector<Candidate> candidates_at(const Mesh& mesh, const Anchor& anchor,
                                     const CandidateOptions& options) {
  return candidates_over(mesh, anchor, {options.alpha_deg * kDeg}, candidate_betas(options),
                         options);
}

void prune_candidates(std::vector<Candidate>& candidates, int reach) {
  const int n = static_cast<int>(candidates.size());
  std::vector<char> keep(n, 0);
  auto mark = [&](int i) {
    for (int j = std::max(0, i - reach); j <= std::min(n - 1, i + reach); ++j) keep[j] = 1;
  };
  // Neighbours in candidate order that belong to one sweep (same alpha).
  auto same_sweep = [&](int i, int j) { return candidates[i].alpha == candidates[j].alpha; };
  for (int i = 0; i < n; ++i) {
    const bool has_prev = i > 0 && same_sweep(i - 1, i);
    const bool has_next = i + 1 < n && same_sweep(i, i + 1);
    if (has_next && (candidates[i].natural < 0) != (candidates[i + 1].natural < 0)) mark(i);
    for (auto get : {+[](const Candidate& c) { return c.cut.circumference; },
                     +[](const Candidate& c) { return c.cut.area; }}) {
      const double v = get(candidates[i]);
      if ((!has_prev || v <= get(candidates[i - 1])) && (!has_next || v <= get(candidates[i + 1])))
        mark(i);
    }
  }
  if (std::find(keep.begin(), keep.end(), 1) == keep.end()) return;
  std::vector<Candidate> kept;
  for (int i = 0; i < n; ++i)
    if (keep[i]) kept.push_back(std::move(candidates[i]));
  candidates = std::move(kept);
}

Result<Cut> recut_candidate(const Mesh& mesh, const Candidate& candidate,
                            const CutOptions& options) {
  if (!candidate.cut.polygon.empty()) return candidate.cut;
  return cut_mesh(mesh, candidate.plane, candidate.anchor_face, candidate.anchor_point, options);
}

namespace {

// The layered graph with every node's and every edge's cost evaluated once, and the
// least costs to reach each node from the first layer (forward) and to finish from it.
class LayeredGraph {
 public:
  LayeredGraph(const std::vector<std::vector<Candidate>>& layers, const Weights& weights)
      : layers_(layers) {
    for (const auto& [name, w] : weights) {
      if (w <= 0) continue;
      if (auto u = make_unary_criterion(name)) unary_.emplace_back(w, std::move(u));
      if (auto p = make_pair_criterion(name)) pair_.emplace_back(w, std::move(p));
    }
    const std::size_t n = layers.size();
    node_.resize(n);
    edge_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      assert(!layers[i].empty() && "every layer needs a candidate");
      for (const auto& c : layers[i]) node_[i].push_back(unary_cost(c));
      if (i == 0) continue;
      const auto& prev = layers[i - 1];
      edge_[i].resize(prev.size() * layers[i].size());
      for (std::size_t p = 0; p < prev.size(); ++p)
        for (std::size_t q = 0; q < layers[i].size(); ++q)
          edge_[i][p * layers[i].size() + q] = pair_cost(prev[p], layers[i][q]);
    }
  }

  // Forward: least cost of a path from layer 0 ending at (i, q), q's own cost included.
  void forward() {
    const std::size_t n = layers_.size();
    fwd_.assign(n, {});
    fwd_from_.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = layers_[i].size();
      fwd_[i].assign(k, std::numeric_limits<double>::infinity());
      fwd_from_[i].assign(k, -1);
      if (i == 0) {
        fwd_[0] = node_[0];
        continue;
      }
      for (std::size_t q = 0; q < k; ++q) {
        for (std::size_t p = 0; p < layers_[i - 1].size(); ++p) {
          const double c = fwd_[i - 1][p] + edge_[i][p * k + q];
          if (c < fwd_[i][q]) {
            fwd_[i][q] = c;
            fwd_from_[i][q] = static_cast<int>(p);
          }
        }
        fwd_[i][q] += node_[i][q];
      }
    }
  }

  // Backward: least cost of finishing from (i, p) to the last layer, p's own cost excluded.
  void backward() {
    const std::size_t n = layers_.size();
    bwd_.assign(n, {});
    bwd_to_.assign(n, {});
    bwd_[n - 1].assign(layers_[n - 1].size(), 0);
    bwd_to_[n - 1].assign(layers_[n - 1].size(), -1);
    for (std::size_t i = n - 1; i-- > 0;) {
      const std::size_t k = layers_[i + 1].size();
      bwd_[i].assign(layers_[i].size(), std::numeric_limits<double>::infinity());
      bwd_to_[i].assign(layers_[i].size(), -1);
      for (std::size_t p = 0; p < layers_[i].size(); ++p) {
        for (std::size_t q = 0; q < k; ++q) {
          const double c = edge_[i + 1][p * k + q] + node_[i + 1][q] + bwd_[i + 1][q];
          if (c < bwd_[i][p]) {
            bwd_[i][p] = c;
            bwd_to_[i][p] = static_cast<int>(q);
          }
        }
      }
    }
  }

  double through(std::size_t i, std::size_t q) const { return fwd_[i][q] + bwd_[i][q]; }

  // The least-cost path through (i, q) (both passes done).
  std::vector<int> path_through(std::size_t i, int q) const {
    std::vector<int> choice(layers_.size());
    choice[i] = q;
    for (std::size_t j = i; j > 0; --j) choice[j - 1] = fwd_from_[j][choice[j]];
    for (std::size_t j = i; j + 1 < layers_.size(); ++j) choice[j + 1] = bwd_to_[j][choice[j]];
    return choice;
  }

  // The least-cost path (forward pass done).
  DpResult best() const {
    const std::size_t n = layers_.size();
    const auto last = std::min_element(fwd_[n - 1].begin(), fwd_[n - 1].end());
    std::vector<int> choice(n);
    choice[n - 1] = static_cast<int>(last - fwd_[n - 1].begin());
    for (std::size_t i = n - 1; i > 0; --i) choice[i - 1] = fwd_from_[i][choice[i]];
    return result(std::move(choice));
  }

  // The path's total and its weighted cost by criterion, for the report and the viewer.
  DpResult result(std::vector<int> choice) const {
    DpResult r;
    for (std::size_t i = 0; i < choice.size(); ++i) {
      const Candidate& c = layers_[i][choice[i]];
      r.cost += node_[i][choice[i]];
      for (const auto& [w, crit] : unary_) r.cost_by_criterion[crit->name()] += w * crit->cost(c);
      if (i == 0) continue;
      const Candidate& a = layers_[i - 1][choice[i - 1]];
      r.cost += edge_[i][choice[i - 1] * layers_[i].size() + choice[i]];
      for (const auto& [w, crit] : pair_) r.cost_by_criterion[crit->name()] += w * crit->cost(a, c);
    }
    r.choice = std::move(choice);
    return r;
  }

 private:
  double unary_cost(const Candidate& c) const {
    double s = 0;
    for (const auto& [w, crit] : unary_) s += w * crit->cost(c);
    return s;
  }
  double pair_cost(const Candidate& a, const Candidate& b) const {
    double s = 0;
    for (const auto& [w, crit] : pair_) s += w * crit->cost(a, b);
    return s;
  }

  const std::vector<std::vector<Candidate>>& layers_;
  std::vector<std::pair<double, std::unique_ptr<UnaryCriterion>>> unary_;
  std::vector<std::pair<double, std::unique_ptr<PairCriterion>>> pair_;
  std::vector<std::vector<double>> node_;  // per layer, per candidate
  std::vector<std::vector<double>> edge_;  // per layer i > 0: (p in i-1) * k_i + (q in i)
  std::vector<std::vector<double>> fwd_, bwd_;
  std::vector<std::vector<int>> fwd_from_, bwd_to_;
};

}  // namespace

DpResult least_cost_path(const std::vector<std::vector<Candidate>>& layers,
                         const Weights& weights) {
  if (layers.empty()) return {};
  LayeredGraph graph(layers, weights);
  graph.forward();
  return graph.best();
}

std::vector<DpResult> alternative_paths(
    const std::vector<std::vector<Candidate>>& layers, const Weights& weights,
    const std::function<bool(const std::vector<int>& choice)>& accept, int max_paths) {
  std::vector<DpResult> out;
  if (layers.empty() || max_paths <= 0) return out;
  LayeredGraph graph(layers, weights);
  graph.forward();
  graph.backward();
  struct Node {
    double cost;
    int layer, index;
  };
  std::vector<Node> nodes;
  for (std::size_t i = 0; i < layers.size(); ++i)
    for (std::size_t q = 0; q < layers[i].size(); ++q)
      nodes.push_back({graph.through(i, q), static_cast<int>(i), static_cast<int>(q)});
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const Node& a, const Node& b) { return a.cost < b.cost; });
  // A node on a path already seen has that path as its own least-cost path through it (or
  // one as cheap), so it is skipped: each path is looked at once.
  std::vector<std::vector<char>> seen(layers.size());
  for (std::size_t i = 0; i < layers.size(); ++i) seen[i].assign(layers[i].size(), 0);
  for (const Node& node : nodes) {
    if (seen[node.layer][node.index]) continue;
    std::vector<int> choice = graph.path_through(node.layer, node.index);
    for (std::size_t i = 0; i < choice.size(); ++i) seen[i][choice[i]] = 1;
    if (!accept(choice)) continue;
    out.push_back(graph.result(std::move(choice)));
    if (static_cast<int>(out.size()) >= max_paths) break;
  }
  return out;
}

}  // namespace sketchbone::selection
