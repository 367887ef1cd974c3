#include "core/pca.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace sketchbone {

Pca principal_components(const std::vector<Eigen::Vector3d>& points) {
  Pca pca;
  for (const auto& p : points) pca.centroid += p;
  pca.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - pca.centroid) * (p - pca.centroid).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  for (int i = 0; i < 3; ++i) {
    pca.axes[i] = eig.eigenvectors().col(2 - i);
    pca.values[i] = std::max(0.0, eig.eigenvalues()[2 - i]);
  }
  return pca;
}

}  // namespace sketchbone
