// The pose fit's hand-derived Jacobians against Ceres's numeric differentiation
// (ceres::GradientChecker, central differences), at random unit quaternions: the
// residuals are polynomials in the quaternions' components, and the Jacobians their exact
// derivatives, so they agree in the whole 4-space, not only along the sphere.

#include "deform/pose_costs.h"

#include <ceres/gradient_checker.h>

#include <random>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using namespace deform::costs;  // NOLINT(google-build-using-namespace)

// A chain of `bones` bones with `per_bone` samples each, bent a little at every joint.
ChainSamples make_chain(int bones, int per_bone) {
  ChainSamples c;
  c.root = Vector3d(0.1, -0.2, 0.3);
  std::vector<double> cum{0};
  for (int b = 0; b < bones; ++b) {
    c.rest_bone.push_back(Vector3d(0.3, 0.05 * b, -0.02 * b));
    cum.push_back(cum.back() + c.rest_bone.back().norm());
  }
  c.total = cum.back();
  for (int b = 0; b < bones; ++b)
    for (int k = 1; k <= per_bone; ++k) {
      c.bone.push_back(b);
      c.t.push_back(static_cast<double>(k) / per_bone);
      c.fraction.push_back((cum[b] + c.t.back() * c.rest_bone[b].norm()) / c.total);
    }
  return c;
}

std::vector<std::array<double, 4>> random_rotations(int n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  std::vector<std::array<double, 4>> q(n);
  for (auto& r : q) {
    Eigen::Vector4d v(g(rng), g(rng), g(rng), g(rng));
    v.normalize();
    r = {v[0], v[1], v[2], v[3]};
  }
  return q;
}

// The cost's Jacobians checked at `q` (one block per bone it depends on).
void expect_jacobians_match(const ceres::CostFunction& cost,
                            const std::vector<std::array<double, 4>>& q, const char* what) {
  std::vector<const double*> blocks;
  for (std::size_t b = 0; b < cost.parameter_block_sizes().size(); ++b) blocks.push_back(q[b].data());
  // The checker differentiates by Ridders' extrapolation from a first step of 1% of each
  // parameter; a contact's residual is smooth only piecewise (its nearest point clamps at
  // the segment's ends), with kinks that close: the extrapolation starts at 0.01%.
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = 1e-4;
  const std::vector<const ceres::Manifold*>* euclidean = nullptr;  // the 4-space
  const ceres::GradientChecker checker(&cost, euclidean, options);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), 1e-6, &results)) << what << "\n" << results.error_log;
  EXPECT_LT(results.maximum_relative_error, 1e-6) << what;
  // (and the check is not vacuous: some derivative is not zero)
  double largest = 0;
  for (const auto& j : results.jacobians) largest = std::max(largest, j.cwiseAbs().maxCoeff());
  EXPECT_GT(largest, 1e-3) << what;
}

TEST(PoseCosts, SampleJacobiansMatchNumericDifferentiation) {
  std::mt19937 rng(11);
  const ChainSamples chain = make_chain(4, 3);
  Camera perspective = look_at(Vector3d(0.6, 0.1, 0), Vector3d(0.3, 0.4, 1), 3);
  Camera ortho = perspective;
  ortho.ortho_height = 2;
  for (const Camera* cam : {&perspective, &ortho}) {
    const Projector projector(*cam);
    for (int trial = 0; trial < 5; ++trial) {
      const auto q = random_rotations(4, rng);
      for (std::size_t s = 0; s < chain.bone.size(); ++s) {
        const SampleCost cost(chain, projector, s, Vector2d(400, 300), 1.0 / 250);
        expect_jacobians_match(cost, q, cam->orthographic() ? "sample, orthographic" : "sample");
      }
    }
  }
}

TEST(PoseCosts, DepthJacobiansMatchNumericDifferentiation) {
  std::mt19937 rng(12);
  const ChainSamples chain = make_chain(4, 3);
  const Vector3d forward = Vector3d(0.2, -0.3, -1).normalized();
  for (int trial = 0; trial < 5; ++trial) {
    const auto q = random_rotations(4, rng);
    for (int joint = 1; joint <= 4; ++joint) {
      const DepthCost cost(chain, forward, joint, Vector3d(0.5, 0.2, 0.1), 0.02);
      expect_jacobians_match(cost, q, "depth");
    }
  }
}

TEST(PoseCosts, ContactJacobiansMatchNumericDifferentiation) {
  std::mt19937 rng(13);
  const ChainSamples chain = make_chain(4, 3);
  std::vector<Vector3d> rest_joints{chain.root};
  for (const auto& b : chain.rest_bone) rest_joints.push_back(rest_joints.back() + b);
  auto blend = [](std::initializer_list<std::pair<int, double>> bones) {
    skeleton::Influences inf;
    for (const auto& [bone, weight] : bones) {
      inf.bone[inf.count] = bone;
      inf.weight[inf.count++] = weight;
    }
    return inf;
  };
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const auto q = random_rotations(4, rng);
    deform::Contact c;
    // A point of the last bone near an axis segment of the first two: where the pose folds
    // the chain, the point comes within the clearance.
    c.point = rest_joints[3] + Vector3d(0.1, 0.02, 0.01);
    c.point_influences = blend({{3, 0.7}, {2, 0.3}});
    c.axis = {rest_joints[0] + Vector3d(0.05, 0, 0), rest_joints[2]};
    c.axis_influences = {blend({{0, 1}}), blend({{1, 0.6}, {0, 0.4}})};
    c.clearance = 10;  // always short of it: the residual is active
    const ContactCost cost(chain, rest_joints, c, 20);
    double residual = 0;
    std::vector<const double*> blocks;
    for (std::size_t b = 0; b < cost.parameter_block_sizes().size(); ++b)
      blocks.push_back(q[b].data());
    ASSERT_TRUE(cost.Evaluate(blocks.data(), &residual, nullptr));
    active += residual > 0;
    expect_jacobians_match(cost, q, "contact");
  }
  EXPECT_EQ(active, 40);
}

}  // namespace
}  // namespace sketchbone::testing
