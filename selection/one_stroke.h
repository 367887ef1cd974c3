#pragma once
// One-stroke selection (seed §4): the stroke is the skeleton's projection on the surface.
// Cutting planes at anchors along it are oriented by one of the seed's optimisers — the
// surface normals alone, iterative local optimisation, local optimisation with global
// sweeps, clustered normals, or dynamic programming over candidate tilts — and the
// skeleton runs through the cut centres; the region of interest lies between the first
// and the last cut. Dynamic programming also offers alternative interpretations (§4.6):
// the least-cost paths through each candidate in order of cost, clustered so that each
// one offered differs genuinely from those before it.

#include <memory>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "selection/plane_dp.h"
#include "selection/selection.h"
#include "selection/surface_stroke.h"

namespace sketchbone::selection {

/// "normals", "local", "sweep", "cluster", "dp". @return the method, or Error{invalid_method}
Result<OneStrokeMethod> parse_one_stroke_method(const std::string& name);
std::string method_name(OneStrokeMethod method);
std::vector<std::string> one_stroke_method_names();

/// Iterative local optimisation (seed §4.1): each step turns every plane by a weighted sum
/// of what its criteria suggest, computed from the previous step's planes.
struct LocalOptions {
  int iterations = 40;
  double gain = 0.5;               // fraction of the summed suggestion taken per step
  double max_step_deg = 4;         // a plane turns at most this much per step (each angle)
  double alpha_range_deg = 40;     // alpha stays within 90° ± this (seed §4.2's clamp)
  double beta_range_deg = 80;      // |beta| stays within this
  double neighbour_weight = 0.5;   // the four neighbour-angle criteria (alpha, beta; both sides)
  double intersection_weight = 1;  // fraction of the cut beyond a neighbour's plane
  double natural_weight = 0.5;     // the two natural rotations from the normals along the cut
  // Global sweeps (seed §4.3, method "sweep"): every `sweep_every` steps each plane takes
  // the orientation of a predecessor; a leader passes its own to `sweep_reach` successors.
  int sweep_every = 5;
  int sweep_reach = 1;
};

/// Normal clustering (seed §4.3, method "cluster"): consecutive anchors whose normals lie
/// within `max_angle_deg` of their cluster's mean form a cluster; normals are smoothed
/// within their cluster only; a cluster of fewer than `min_size` anchors between two
/// that agree is a singularity (a bump) and takes their normals. Then local optimisation.
struct ClusterOptions {
  double max_angle_deg = 25;
  int min_size = 4;
  int smoothing = 3;  // half-width of the moving average within a cluster (anchors)
};

/// How alpha joins the optimisation in "dp" (the seed fixes alpha and could not afford
/// optimising both; §4.6 suggests alternating passes). Alternating is the default: on the
/// method table it is never worse than alpha fixed and halves the plane-normal error on
/// most shapes, at 1.7 times the time; the grid is ten times slower and no better.
enum class JointAlphaBeta {
  kNone,       // alpha = 90° (perpendicular to the stroke), beta by DP
  kAlternate,  // DP over beta, then over alpha with beta kept, then beta again
  kGrid,       // one DP over a grid of (alpha, beta) candidates
};

/// "fixed", "alternate", "grid". @return the mode, or Error{invalid_step}
Result<JointAlphaBeta> parse_alpha_mode(const std::string& name);
std::string alpha_mode_name(JointAlphaBeta mode);

struct OneStrokeOptions {
  StrokeOptions stroke;
  OneStrokeMethod method = OneStrokeMethod::kDp;
  CandidateOptions candidates;
  Weights weights = default_weights();
  LocalOptions local;
  ClusterOptions cluster;
  JointAlphaBeta joint = JointAlphaBeta::kAlternate;
  double alpha_span_deg = 24;        // joint: alpha candidates within 90° ± this
  double alpha_step_deg = 3;         // alternate: alpha candidate spacing
  double grid_alpha_step_deg = 12;   // grid: alpha spacing (beta keeps its spacing)
  bool prune = false;                // keep only candidates near zeros of the natural rotation and
                                     // near minima of circumference and area (§4.5)
  int anchors = 0;                   // anchors along the stroke, ends included; 0: automatic
                                     // (about three per limb radius, 8 to 128)
  double max_cut_growth = 4;         // no candidate's cut is longer than this times the median
                                     // cut perpendicular to the stroke (the limb's scale)
  double larger_part_jump = 1.6;     // > 0: a stroke begun or ended on a part whose
                                     // perpendicular cuts drop by this ratio in one step to
                                     // the limb's starts the limb at the step; 0: never
  int max_interpretations = 8;       // dp: at most this many interpretations are offered
  double distinct_angle_deg = 15;    // two interpretations differ at an anchor when their
  double distinct_offset = 0.5;      // planes differ by this angle or their centres by this
                                     // fraction of the local radius ...
  double distinct_fraction = 0.2;    // ... at this fraction of the anchors (at least two)
  unsigned threads = 0;              // for the candidate cuts; 0: one per core
  int max_candidate_cuts = 100'000;  // anchors × candidates per anchor: more is refused
                                     // (invalid_step), as it would take minutes and gigabytes
};

/// Selects along one screen stroke seen through the camera.
/// @return the selection, or Error{invalid_stroke | stroke_misses_mesh | stroke_too_short |
///         stroke_has_loop | stroke_reverses | invalid_method | invalid_weights | no_cut |
///         overlapping_ends | region_not_separated}
Result<Selection> select_one_stroke(const MeshIndex& index, const Camera& camera,
                                    const ScreenStroke& stroke,
                                    const OneStrokeOptions& options = {});

/// The same from a stroke already on the surface.
Result<Selection> select_one_stroke(const MeshIndex& index, const SurfaceStroke& stroke,
                                    const OneStrokeOptions& options = {});

/// The k-th interpretation (0 = most likely) of a one-stroke selection: its planes, cuts,
/// skeleton and ROI. @return the selection, or Error{no_such_interpretation}
Result<Selection> interpretation_of(const MeshIndex& index, const Selection& selection, int k);

/// Screen-stroke defects that no optimiser can interpret (seed §6): a loop (the stroke
/// crosses itself) or a sudden reversal of direction. Jitter below `scale_px` is ignored.
/// @return ok, or Error{stroke_has_loop | stroke_reverses}
Status check_stroke_shape(const ScreenStroke& stroke, double scale_px = 4);

}  // namespace sketchbone::selection
