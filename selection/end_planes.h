#pragma once
// End planes from end strokes (seed §5.1, §5.3).

#include "selection/plane_dp.h"
#include "selection/surface_stroke.h"

namespace sketchbone::selection {

enum class EndPlaneMethod {
  kRegression,  // §5.1: the PCA regression plane of the stroke's surface points
  kAxis,        // §5.3: the first principal component is an axis of the plane; the
                // rotation about it is optimised (least circumference, natural normals)
};

struct EndPlaneOptions {
  EndPlaneMethod method = EndPlaneMethod::kRegression;
  double axis_range_deg = 80;      // rotations tried about the axis: -range..range
  double axis_step_deg = 2;
  double min_planarity = 0.01;     // regression needs lambda2 / lambda1 above this (a bent
                                   // stroke); a straight stroke falls back to the axis method
  CutOptions cut;
};

struct EndPlane {
  Plane plane;
  SurfacePoint anchor;   // the stroke point the cut goes through
  Cut cut;
  bool fell_back = false;  // regression was impossible (straight stroke): axis used
};

/// The end plane of one stroke and its cut through the stroke.
/// @return the plane, or Error{stroke_too_short | no_cut}
Result<EndPlane> end_plane_from_stroke(const Mesh& mesh, const SurfaceStroke& stroke,
                                       const EndPlaneOptions& options = {});

}  // namespace sketchbone::selection
