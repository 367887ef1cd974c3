#pragma once
// End planes from end strokes (seed §5.1, §5.3).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "selection/plane_dp.h"
#include "selection/surface_stroke.h"

namespace sketchbone::selection {

enum class EndPlaneMethod {
  kRegression,  // §5.1: the PCA regression plane of the stroke's surface points
  kAxis,        // §5.3: the first principal component is an axis of the plane; the
                // rotation about it is optimised (least circumference, natural normals)
};

/// "regression", "axis". @return the method, or Error{invalid_step}
Result<EndPlaneMethod> parse_end_plane_method(const std::string& name);
std::string end_plane_method_name(EndPlaneMethod method);

struct EndPlaneOptions {
  EndPlaneMethod method = EndPlaneMethod::kRegression;
  double axis_range_deg = 80;  // rotations tried about the axis: -range..range
  double axis_step_deg = 2;
  double max_axis_tilt_deg = 15;  // the axis may turn this far from the stroke's main
                                  // direction in the natural refinement (§5.3)
  int refine_iterations = 4;      // natural refinement steps of the axis method
  double min_planarity = 0.01;    // regression needs lambda2 / lambda1 above this (a bent
                                  // stroke); a straight stroke falls back to the axis method
  double view_plane_sine = 0.05;  // a regression plane that (nearly) contains the eye, or
                                  // the view direction of an orthographic camera, is just
                                  // the viewing plane of a straight screen stroke: it says
                                  // nothing about depth, so the axis method is used
  double min_cut_cover = 0.2;     // the stroke covers at least this fraction of its cut's
                                  // circumference (a stroke across a limb covers about half):
                                  // less is stroke_too_short, whatever the mesh's edges
  double max_obliqueness = 0.6;   // an end cut must cross the limb: a plane whose cut is more
                                  // oblique than this (cut_obliqueness: the surface normals
                                  // along it lean into the plane's normal) grazes the surface
                                  // and cuts a cap off it, and is not taken
  CutOptions cut;
};

struct EndPlane {
  Plane plane;
  SurfacePoint anchor;  // the stroke point the cut goes through
  Cut cut;
  std::optional<std::pair<Plane, Cut>> unrefined;  // the axis method's plane before the
                                                   // natural refinement, if that moved it
  bool fell_back = false;          // regression was uninformative (a straight stroke in 3D, or a
                                   // straight screen stroke): the axis method was used
  bool grazed = false;             // the stroke's own plane (regression, or every rotation the axis
                                   // method tried) grazed the limb: a plane across it was used
  double obliqueness = 0;          // of the cut taken (cut_obliqueness)
  std::vector<std::string> notes;  // a sentence per fallback that leaves nothing in doubt
  std::vector<std::string> warnings;  // a sentence per fallback a person should look at
};

/// The end plane of one stroke and its cut through the stroke; the camera it was drawn
/// through, when given, lets a viewing plane be recognised.
/// @return the plane, or Error{stroke_too_short | no_cut | end_cut_not_across}
Result<EndPlane> end_plane_from_stroke(const Mesh& mesh, const SurfaceStroke& stroke,
                                       const EndPlaneOptions& options = {},
                                       const Camera* camera = nullptr);

}  // namespace sketchbone::selection
