#pragma once
// Two-stroke selection (seed §5): one stroke across the limb where the region begins, one
// where it ends. Each gives an end plane; the geodesic between the end cuts stands in for
// the skeleton's projection; inner planes along it are chosen by dynamic programming with
// both ends fixed; the skeleton runs through the cut centres.

#include "core/camera.h"
#include "core/mesh_index.h"
#include "selection/end_planes.h"
#include "selection/geodesic.h"
#include "selection/plane_dp.h"
#include "selection/selection.h"
#include "selection/surface_stroke.h"

namespace sketchbone::selection {

struct TwoStrokeOptions {
  // An end stroke's length is judged against the cut it marks (EndPlaneOptions::
  // min_cut_cover), not against the mesh's mean edge.
  StrokeOptions stroke{.min_length_edges = 0};
  EndPlaneOptions end_planes;
  GeodesicOptions geodesic;
  CandidateOptions candidates;
  Weights weights = default_weights();
  int anchors = 0;            // anchors along the geodesic, ends included; 0: automatic
                              // (about three per limb radius, 8 to 96)
  double max_cut_growth = 3;  // inner cuts longer than this times the longer end cut
                              // are no candidates
  bool alpha_passes = true;   // after the DP over tilts, one over the inner planes' turn
                              // (alpha, 90° +- alpha_span_deg) and one over tilts again
  double alpha_span_deg = 24;
  double alpha_step_deg = 3;
  unsigned threads = 0;  // for the candidate cuts; 0: one per core
};

/// Selects between two screen strokes seen through the camera.
/// @return the selection, or Error{invalid_stroke | stroke_misses_mesh | stroke_too_short |
///         strokes_on_separate_components | no_cut | end_cut_not_across | overlapping_ends |
///         region_not_separated | no_path | strokes_on_different_limbs}
Result<Selection> select_two_strokes(const MeshIndex& index, const Camera& camera,
                                     const ScreenStroke& first, const ScreenStroke& last,
                                     const TwoStrokeOptions& options = {});

/// The same from strokes already on the surface (drawn through camera, when given).
Result<Selection> select_two_strokes(const MeshIndex& index, const SurfaceStroke& first,
                                     const SurfaceStroke& last,
                                     const TwoStrokeOptions& options = {},
                                     const Camera* camera = nullptr);

/// The same from strokes drawn while the view turned (each part through its own camera,
/// selection/surface_stroke.h): a cut drawn all round a limb in one stroke.
Result<Selection> select_two_strokes(const MeshIndex& index, const std::vector<StrokeView>& first,
                                     const std::vector<StrokeView>& last,
                                     const TwoStrokeOptions& options = {});

/// True when the two cut polygons pass through each other.
bool cuts_cross(const Plane& pa, const Cut& a, const Plane& pb, const Cut& b);

}  // namespace sketchbone::selection
