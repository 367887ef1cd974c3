#pragma once
// Screen strokes to surface strokes: the camera's rays cast against the mesh (nearest hit),
// samples that miss dropped, jitter filtered, jumps across silhouettes cut off, and the
// result resampled evenly by 3D arc length.

#include <vector>

#include "core/camera.h"
#include "core/mesh_index.h"

namespace sketchbone::selection {

using ScreenStroke = std::vector<Eigen::Vector2d>;  // pixels in the order drawn

/// Checks a screen stroke drawn through a camera: at least one point, every point finite
/// and within one view's width or height of the view (a stroke may run past the view's
/// edge, not far away from it). @return ok, or Error{invalid_stroke}
Status validate_stroke(const Camera& camera, const ScreenStroke& pixels);

struct StrokeOptions {
  double max_sample_spacing_px = 0.5;  // the screen stroke is resampled to this spacing,
  int max_samples = 1 << 16;           // or coarser, to at most this many samples a part
  double smoothing_px = 2.0;           // jitter filter: Gaussian sigma along the stroke (px)
  double spacing = 0;                  // 3D spacing of the result; 0: half the mean edge
  double jump_factor = 12;             // a step longer than this many pixel footprints (plus
                                       // one mean edge) leaves the surface part: cut there
  double min_length_edges = 1;         // shorter (in mean edge lengths), and not across the
                                       // limb's outline: stroke_too_short (a stroke along a
                                       // limb is also judged against the limb's thickness)
  double outline_deg = 25;             // an end within this of edge-on is at the outline
};

struct SurfaceStroke {
  std::vector<SurfacePoint> points;  // first to last, evenly spaced
  double length = 0;                 // 3D arc length
  int missed_samples = 0;            // screen samples whose ray missed the mesh
  int cut_samples = 0;               // samples dropped beyond a jump across a silhouette
};

/// Projects a screen stroke onto the surface through the camera.
/// @return the surface stroke, or Error{invalid_stroke | stroke_misses_mesh | stroke_too_short}
Result<SurfaceStroke> project_stroke(const MeshIndex& index, const Camera& camera,
                                     const ScreenStroke& pixels, const StrokeOptions& options = {});

/// One part of a stroke drawn while the view turned, seen through the camera of its part
/// (the viewer turns the mesh as the pen nears its silhouette, so that a cut can be drawn
/// all round a limb in one stroke, seed §6).
struct StrokeView {
  Camera camera;
  ScreenStroke pixels;
};

/// Projects a stroke drawn through several cameras in turn onto the surface: each part
/// through its own camera, the parts joined where the surface under the pen slid as the
/// view turned (a jump across a silhouette still cuts the stroke there).
/// @return the surface stroke, or Error{invalid_stroke | invalid_camera |
///         stroke_misses_mesh | stroke_too_short}
Result<SurfaceStroke> project_stroke(const MeshIndex& index, const std::vector<StrokeView>& views,
                                     const StrokeOptions& options = {});

/// Resamples a polyline evenly (by arc length) into `count` points, ends kept.
std::vector<Eigen::Vector3d> resample_polyline(const std::vector<Eigen::Vector3d>& points,
                                               int count);

/// Arc length of a polyline.
double polyline_length(const std::vector<Eigen::Vector3d>& points);

}  // namespace sketchbone::selection
