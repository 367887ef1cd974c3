#pragma once
// Drawing a cut all the way round a limb in one stroke (seed §6: "the mesh could be
// turned while the user draws"). While a stroke is held near the mesh's silhouette, the
// view turns about the limb under the pen, bringing the surface beyond the silhouette
// round; the pen goes on round the limb's section — the cut by the plane the drawn arc
// lies in — as far as each new view shows it, and what lies in front is clipped away.
//
// The caller keeps time and input: it asks `near_silhouette` each frame while the pen is
// held, starts the turn with `start_section_turn` once it has been held long enough, and
// calls `step_section_turn` each frame after that, until it returns nothing.

#include <optional>
#include <vector>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "core/result.h"

namespace sketchbone::selection {

struct SectionTurnOptions {
  double facing = 0.3;        // |cos| of the pen's surface normal to the view: below, near
  int outline_px = 5;         // or the outline is this close ahead of the pen
  double speed_deg_s = 90;    // how fast it turns
  double grazing = 0.05;      // a section point is seen where its face is no more edge-on (|cos|)
  double stall_deg = 120;     // the turn stops when the pen has not gone on for this long
  double tilt_kept_deg = 15;  // the view tilts toward the section's plane down to this angle
};

/// A turn under way: about `axis` through `pivot`, the pen at the section's point `at`.
struct SectionTurn {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY(), pivot = Eigen::Vector3d::Zero();
  double reach = 0;      // the view is clipped this far in front of the pivot,
  double clearance = 0;  // or, where something nearer hides the pen, this far in front of it
  std::vector<Eigen::Vector3d> loop;  // the section (the cut), as its segments' middles
  std::vector<FaceHandle> faces;      // the face each lies in
  int at = 0, step = 1;               // the loop's point at the pen, the way on
  Eigen::Vector2d pen{0, 0};          // where that point is seen
  double stalled_deg = 0;             // turned since the pen last went on
};

/// The plane a stroke drawn round a limb lies in, by its normal (the limb's axis), or
/// nothing while it is too short or too straight to say.
std::optional<Eigen::Vector3d> arc_plane_normal(const std::vector<Eigen::Vector3d>& points,
                                                double mean_edge);

/// The outline of the surface under `from` along `dir` (unit, pixels): on from it while
/// the surface goes on (no farther than `reach_px`), or back to it when `from` is off.
std::optional<Eigen::Vector2d> outline_near(const MeshIndex& index, const Camera& camera,
                                            const Eigen::Vector2d& from, const Eigen::Vector2d& dir,
                                            int reach_px);

/// Whether the pen at `pen` (going along `pen_dir`, unit) is near the silhouette: the
/// surface under it nearly edge-on, or the outline (or another part in front) a few pixels
/// on. @return the surface under the pen when it is, nothing otherwise
std::optional<RayHit> near_silhouette(const MeshIndex& index, const Camera& camera,
                                      const Eigen::Vector2d& pen, const Eigen::Vector2d& pen_dir,
                                      const SectionTurnOptions& options = {});

/// The turn about the limb's section under the pen (at pixel `pen`, on the surface at
/// `hit`), whose plane is the one the stroke's surface points `drawn` lie in.
/// @return the turn; Error{too_little_drawn} while the stroke does not yet say which way
/// it goes round, Error{no_section} where the section does not close round the pen or the
/// limb points at the eye
Result<SectionTurn> start_section_turn(const MeshIndex& index, const Camera& camera,
                                       const Eigen::Vector2d& pen, const RayHit& hit,
                                       const std::vector<Eigen::Vector3d>& drawn,
                                       const SectionTurnOptions& options = {});

/// Where the view shows the section's point i, or nothing where it does not (its face is
/// not the first the ray meets, or is seen edge-on).
std::optional<Eigen::Vector2d> section_point_shown(const MeshIndex& index, const SectionTurn& turn,
                                                   const Camera& camera, int i,
                                                   const SectionTurnOptions& options = {});

struct SectionTurnStep {
  Camera camera;        // turned (and tilted toward the section's plane), clipped in front
  int at = 0;           // the section's point the pen is at now
  Eigen::Vector2d pen;  // where the new view shows it
};

/// The turn `dt` seconds on from `camera`: the new view and the pen's point in it; `turn`
/// keeps how long the pen has stalled. @return nothing when the turn must stop (the section
/// goes on out of sight, or the pen has not gone on for `stall_deg`)
std::optional<SectionTurnStep> step_section_turn(const MeshIndex& index, SectionTurn& turn,
                                                 const Camera& camera, double dt,
                                                 const SectionTurnOptions& options = {});

}  // namespace sketchbone::selection
