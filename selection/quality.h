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
  // the skeleton (one limb between two strokes: 0 to 3% on 15 limbs of 7 real meshes;
  // strokes on two limbs: 23% to 98%).
  double refuse_far_fraction = 0.15;
  // Warned for (either mode).
  double warn_far_fraction = 0.05;
  double warn_area_ratio = 1.2;  // one limb: 0.5 to 1.0 on the same 15 limbs
  double warn_cut_ratio = 2.5;
  double warn_turn_deg = 60;  // one limb: at most 32 degrees on the same 15 limbs
  // (End cuts more oblique than EndPlaneOptions::max_obliqueness are not taken at all; a
  // one-stroke selection's last cut lies over the limb's rounded tip, oblique by nature.)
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
