#pragma once
// A selection's measures of itself: numbers a caller can test, and what the selection is
// refused or warned for when they say it is not one limb (README, "When a selection
// doubts itself").

#include "core/mesh_index.h"
#include "selection/selection.h"

namespace sketchbone::selection {

struct QualityLimits {
  double far_radii = 2;
  // Refused as strokes_on_different_limbs (two strokes): this much of the ROI lies far from
  // the skeleton (one limb selected between two strokes has none; strokes on two limbs of
  // human_man, 46% to 91%).
  double refuse_far_fraction = 0.3;
  // Warned for (either mode).
  double warn_far_fraction = 0.05;
  double warn_area_ratio = 1.6;
  double warn_cut_ratio = 2.5;
  double warn_turn_deg = 100;
  double warn_obliqueness = 0.5;  // two strokes' end cuts (a one-stroke selection's last cut
                                 // lies over the limb's rounded tip, oblique by nature)
};

/// The measures of a selection made on the indexed mesh.
Quality measure_quality(const MeshIndex& index, const Selection& selection,
                        const QualityLimits& limits = {});

/// A sentence per measure past its warning limit (empty when none is).
std::vector<std::string> quality_warnings(const Selection& selection,
                                          const QualityLimits& limits = {});

/// Error{strokes_on_different_limbs} when a two-stroke selection's measures say its strokes
/// lie on different limbs (the region between them is not one limb's cylinder); ok else.
Status refuse_if_not_one_limb(const Selection& selection, const QualityLimits& limits = {});

/// What a person should know of the selection: the warnings of how it was made, then those
/// of its measures.
std::vector<std::string> all_warnings(const Selection& selection);

}  // namespace sketchbone::selection
