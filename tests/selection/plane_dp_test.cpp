#include "selection/plane_dp.h"

#include <random>
#include <set>

#include "core/mesh_index.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::Candidate;

Candidate synthetic(const Vector3d& normal, double circumference, double area, double ff,
                    const Vector3d& point = Vector3d::Zero()) {
  Candidate c;
  c.plane = {point, normal.normalized()};
  c.cut.circumference = circumference;
  c.cut.area = area;
  c.cut.form_factor = ff;
  const auto [u, v] = selection::plane_basis(c.plane.normal);
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * std::numbers::pi * i / 8;
    c.samples.push_back(point + 0.5 * (std::cos(a) * u + std::sin(a) * v));
  }
  return c;
}

TEST(PlaneDp, LeastCostPathEqualsBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-0.4, 0.4), pos(0.5, 2.0);
  const auto weights = selection::default_weights();
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::vector<Candidate>> layers(4);
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3 + trial % 3; ++k)
        layers[i].push_back(synthetic(Vector3d(u(rng), u(rng), 1), pos(rng), pos(rng), pos(rng) / 2,
                                      Vector3d(0, 0, 0.3 * i)));
    const auto dp = selection::least_cost_path(layers, weights);
    // Brute force over every combination, with the same criteria.
    double best = 1e300;
    std::vector<int> pick(4, 0);
    std::function<void(int)> rec = [&](int i) {
      if (i == 4) {
        std::vector<std::vector<Candidate>> one(4);
        for (int j = 0; j < 4; ++j) one[j] = {layers[j][pick[j]]};
        best = std::min(best, selection::least_cost_path(one, weights).cost);
        return;
      }
      for (std::size_t k = 0; k < layers[i].size(); ++k) {
        pick[i] = static_cast<int>(k);
        rec(i + 1);
      }
    };
    rec(0);
    EXPECT_NEAR(dp.cost, best, 1e-12);
    double sum = 0;
    for (const auto& [name, c] : dp.cost_by_criterion) sum += c;
    EXPECT_NEAR(sum, dp.cost, 1e-9);
  }
}

// Random layers for the tests against brute force: a few candidates per anchor, tilted
// planes with random cut descriptors, the anchors stacked along z.
std::vector<std::vector<Candidate>> random_layers(std::mt19937& rng, int n, int k) {
  std::uniform_real_distribution<double> u(-0.4, 0.4), pos(0.5, 2.0);
  std::vector<std::vector<Candidate>> layers(n);
  for (int i = 0; i < n; ++i)
    for (int q = 0; q < k; ++q)
      layers[i].push_back(synthetic(Vector3d(u(rng), u(rng), 1), pos(rng), pos(rng), pos(rng) / 2,
                                    Vector3d(0, 0, 0.3 * i)));
  return layers;
}

// Every path through the layers with its cost, by enumeration.
std::vector<std::pair<std::vector<int>, double>> every_path(
    const std::vector<std::vector<Candidate>>& layers, const selection::Weights& weights) {
  std::vector<std::pair<std::vector<int>, double>> paths;
  std::vector<int> pick(layers.size(), 0);
  std::function<void(std::size_t)> rec = [&](std::size_t i) {
    if (i == layers.size()) {
      std::vector<std::vector<Candidate>> one(layers.size());
      for (std::size_t j = 0; j < layers.size(); ++j) one[j] = {layers[j][pick[j]]};
      paths.emplace_back(pick, selection::least_cost_path(one, weights).cost);
      return;
    }
    for (std::size_t q = 0; q < layers[i].size(); ++q) {
      pick[i] = static_cast<int>(q);
      rec(i + 1);
    }
  };
  rec(0);
  return paths;
}

TEST(PlaneDp, AlternativesAreTheCheapestPathsThroughEachCandidate) {
  std::mt19937 rng(7);
  const auto weights = selection::default_weights();
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 3 + trial % 3, k = 2 + trial % 4;
    const auto layers = random_layers(rng, n, k);
    const auto all = every_path(layers, weights);
    const auto alternatives = selection::alternative_paths(
        layers, weights, [](const std::vector<int>&) { return true; }, 1000);
    ASSERT_FALSE(alternatives.empty());
    EXPECT_EQ(alternatives.front().choice, selection::least_cost_path(layers, weights).choice);
    std::set<std::vector<int>> distinct;
    for (std::size_t a = 0; a < alternatives.size(); ++a) {
      distinct.insert(alternatives[a].choice);
      if (a > 0) {
        EXPECT_LE(alternatives[a - 1].cost, alternatives[a].cost + 1e-12);
      }
    }
    EXPECT_EQ(distinct.size(), alternatives.size());
    // For every candidate, the cheapest offered path through it is as cheap as the
    // cheapest of all paths through it.
    for (int i = 0; i < n; ++i)
      for (int q = 0; q < k; ++q) {
        double best = 1e300, offered = 1e300;
        for (const auto& [choice, cost] : all)
          if (choice[i] == q) best = std::min(best, cost);
        for (const auto& alt : alternatives)
          if (alt.choice[i] == q) offered = std::min(offered, alt.cost);
        EXPECT_NEAR(offered, best, 1e-9) << "layer " << i << " candidate " << q;
      }
  }
}

TEST(PlaneDp, AlternativesHonourTheFilterAndTheLimit) {
  std::mt19937 rng(11);
  const auto weights = selection::default_weights();
  const auto layers = random_layers(rng, 5, 4);
  // Refuse every path through candidate 0 of the middle layer.
  const auto refused = selection::alternative_paths(
      layers, weights, [](const std::vector<int>& choice) { return choice[2] != 0; }, 1000);
  ASSERT_FALSE(refused.empty());
  for (const auto& alt : refused) EXPECT_NE(alt.choice[2], 0);
  const auto two = selection::alternative_paths(
      layers, weights, [](const std::vector<int>&) { return true; }, 2);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_TRUE(selection::alternative_paths(
                  layers, weights, [](const std::vector<int>&) { return true; }, 0)
                  .empty());
}

TEST(PlaneDp, EachCriterionMeasuresWhatItNames) {
  const Candidate a = synthetic(Vector3d(0, 0, 1), 2, 1, 0.5, Vector3d(0, 0, 0));
  const Candidate b = synthetic(Vector3d(0, 0, 1), 2, 1, 0.5, Vector3d(0, 0, 1));
  const Candidate tilted = synthetic(Vector3d(0, 1, 1), 3, 2, 0.3, Vector3d(0, 0, 0.2));
  auto pair = [](const std::string& name, const Candidate& x, const Candidate& y) {
    return selection::make_pair_criterion(name)->cost(x, y);
  };
  EXPECT_NEAR(pair("angle", a, b), 0, 1e-12);
  EXPECT_NEAR(pair("angle", a, tilted), std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(pair("circumference", a, tilted), 1.0 / 3, 1e-12);
  EXPECT_NEAR(pair("area", a, tilted), 0.5, 1e-12);
  EXPECT_NEAR(pair("form_factor", a, tilted), 0.2, 1e-12);
  // Parallel cuts one behind the other do not intersect; a cut through the other plane does.
  EXPECT_EQ(pair("intersection", a, b), 0);
  EXPECT_GT(pair("intersection", a, tilted), 0.1);
  const Candidate behind = synthetic(Vector3d(0, 0, 1), 2, 1, 0.5, Vector3d(0, 0, -1));
  EXPECT_EQ(pair("intersection", a, behind), 1);  // wrong order along the stroke
  EXPECT_EQ(selection::make_pair_criterion("nope"), nullptr);
  EXPECT_NE(selection::make_unary_criterion("natural"), nullptr);
}

TEST(PlaneDp, NaturalRotationPointsBackToTheCrossSection) {
  const auto shape = make_cylinder(0.25, 2, {20000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  // An anchor on the +z side, stroke along +y: tilting by beta about the binormal.
  auto hit = index.caster.intersect({Vector3d(0.001, 1, 2), Vector3d(0, 0, -1)});
  ASSERT_TRUE(hit);
  selection::Anchor anchor;
  anchor.surface = surface_point(shape.mesh, hit->face, hit->point);
  anchor.tangent = Vector3d(0, 1, 0);
  anchor.binormal = anchor.surface.normal.cross(anchor.tangent);
  for (double beta_deg : {-30.0, -10.0, 0.0, 20.0}) {
    const double beta = beta_deg * std::numbers::pi / 180;
    const selection::Plane plane{hit->point,
                                 selection::plane_normal(anchor, std::numbers::pi / 2, beta)};
    auto cut = selection::cut_mesh(shape.mesh, plane, hit->face, hit->point);
    ASSERT_TRUE(cut.ok());
    const double natural = selection::natural_rotation(plane, *cut, anchor.binormal);
    // A turn about the binormal by +delta lowers beta by delta: the natural turn is
    // +beta, which brings the plane back to the cross-section.
    EXPECT_NEAR(natural, beta, 0.02) << beta_deg;
  }
}

TEST(PlaneDp, WeightsAreValidatedAndZeroDropsACriterion) {
  EXPECT_TRUE(selection::validate_weights(selection::default_weights()).ok());
  EXPECT_EQ(selection::validate_weights({{"colour", 1}}).error().code, "invalid_weights");
  EXPECT_EQ(selection::validate_weights({{"angle", -1}}).error().code, "invalid_weights");
  for (const auto& name : selection::criterion_names())
    EXPECT_TRUE(selection::default_weights().count(name)) << name;
  std::vector<std::vector<Candidate>> layers{
      {synthetic(Vector3d(0, 0, 1), 2, 1, 0.5)},
      {synthetic(Vector3d(0, 1, 1), 3, 1, 0.5, Vector3d(0, 0, 1))}};
  auto w = selection::default_weights();
  w["angle"] = 0;
  const auto dp = selection::least_cost_path(layers, w);
  EXPECT_EQ(dp.cost_by_criterion.count("angle"), 0u);
  EXPECT_GT(dp.cost_by_criterion.at("circumference"), 0);
}

}  // namespace
}  // namespace sketchbone::testing
