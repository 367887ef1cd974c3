#pragma once
// Principal components of a point set: the regression plane of a stroke (seed §5.1), the
// main direction of a stroke (§5.3), the plane of an arc drawn round a limb.

#include <Eigen/Core>
#include <vector>

namespace sketchbone {

struct Pca {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d axes[3];       // unit, by decreasing variance (axes[2]: the plane's normal)
  double values[3] = {0, 0, 0};  // the variances along them (mean squared distances)
};

/// The points' principal components (not empty).
Pca principal_components(const std::vector<Eigen::Vector3d>& points);

}  // namespace sketchbone
