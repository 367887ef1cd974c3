#pragma once
// The result of a selection: cutting planes and their cuts in order, the 3D skeleton
// through the cut centres, the region of interest and how it was found.

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/rigid_motion.h"
#include "selection/end_planes.h"
#include "selection/geodesic.h"
#include "selection/plane_cut.h"
#include "selection/plane_dp.h"
#include "selection/region.h"

namespace sketchbone::selection {

enum class SelectionMode { kOneStroke, kTwoStrokes };
/// "one_stroke", "two_strokes"
std::string mode_name(SelectionMode mode);

/// The one-stroke optimisers (seed §4); two strokes orient their inner planes by kDp.
enum class OneStrokeMethod { kNormals, kLocal, kSweep, kCluster, kDp };

/// One interpretation of a one-stroke selection: the chosen candidate per anchor.
struct Interpretation {
  std::vector<Candidate> planes;  // first to last (descriptors; polygons walked again)
  double cost = 0;
  std::map<std::string, double> cost_by_criterion;
};

/// A selection's measures of itself (selection/quality.h).
struct Quality {
  int far_vertices = 0;       // ROI vertices farther from the skeleton than far_radii local
                              // radii (the cut radius where they are nearest the skeleton)
  double far_fraction = 0;    // of the ROI's vertices
  double roi_area_ratio = 0;  // the ROI's area over the lateral area of its cuts' generalised
                              // cylinder (about 1 to 1.5 for one limb)
  int skeleton_outside = -1;  // skeleton segments whose middle lies outside the mesh (-1:
                              // the mesh is not closed, so inside is not defined)
  double max_cut_ratio = 0;   // the longest cut over the longer end cut
  double max_turn_deg = 0;    // the skeleton's sharpest turn between consecutive segments
  std::array<double, 2> end_obliqueness{0, 0};  // cut_obliqueness of the first and last cut
};

struct Selection {
  SelectionMode mode = SelectionMode::kOneStroke;
  OneStrokeMethod method = OneStrokeMethod::kDp;  // what oriented the (inner) planes
  std::optional<EndPlaneMethod> end_planes;       // two strokes: how the ends were read
  std::vector<std::vector<Eigen::Vector3d>> surface_strokes;
  std::optional<SurfacePath> geodesic;    // two strokes
  std::vector<Plane> planes;              // first to last
  std::vector<Cut> cuts;                  // one per plane
  std::vector<Eigen::Vector3d> skeleton;  // cut centres, first to last
  Region roi;
  bool root_at_first = true;  // the first end cut is attached to the larger rest
  int interpretations = 1;
  int interpretation = 0;  // which one this is (0 = most likely)
  // One stroke, dp: every interpretation offered, and the cut limits they were found with,
  // so that another can be assembled (interpretation_of) without a new optimisation.
  std::shared_ptr<const std::vector<Interpretation>> alternatives;
  CutOptions alternative_cuts;
  double cost = 0;  // optimiser's total cost
  std::map<std::string, double> cost_by_criterion;
  Quality quality;                    // measured once it is made
  std::vector<std::string> warnings;  // what a person should look at (a doubtful fallback)
  std::vector<std::string> notes;     // how it was made, for information (a fallback that
                                      // leaves nothing in doubt)
  std::vector<std::pair<std::string, double>> timings_ms;  // per stage, in order
};

/// The selection moved rigidly (its points, planes, cuts, skeleton and strokes; the mesh
/// elements and measures it names are the same): a nested chain's selection, made on the
/// posed mesh, taken back into the rest frame of the bone it hangs from.
Selection moved_by(const Selection& selection, const RigidMotion& m);

}  // namespace sketchbone::selection
