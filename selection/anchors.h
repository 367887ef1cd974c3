#pragma once
// Anchors along a surface curve and the cutting-plane parameterisation of seed §4: at an
// anchor with stroke tangent t and surface normal n, alpha turns the plane in the tangent
// plane and beta tilts it against the surface; alpha = 90°, beta = 0 is the plane
// perpendicular to the stroke that contains the normal.

#include <vector>

#include "core/mesh_index.h"

namespace sketchbone::selection {

struct Anchor {
  SurfacePoint surface;      // point, face, normal n
  Eigen::Vector3d tangent;   // unit, in the tangent plane, along the curve (t)
  Eigen::Vector3d binormal;  // n x t: the in-plane axis about which beta tilts
  double arc_length = 0;     // from the curve's start
};

/// The normal of the cutting plane at angles (alpha, beta) in radians:
/// cos(beta) * (sin(alpha) t - cos(alpha) b) + sin(beta) n. It points along the curve.
Eigen::Vector3d plane_normal(const Anchor& anchor, double alpha, double beta);

/// `count` anchors evenly spaced by arc length along a surface curve given as points and
/// the face holding each segment (faces.size() == points.size() - 1), ends included.
std::vector<Anchor> anchors_along(const Mesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<FaceHandle>& faces, int count);

}  // namespace sketchbone::selection
