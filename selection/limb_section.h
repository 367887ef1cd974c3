#pragma once
// The limb's cross-section at a surface point, with no stroke to say which way the limb
// runs: of the planes through the point whose cuts close around the limb and cross it
// (the surface normals along the cut lie nearly in the plane), the one with the shortest
// cut says which limb; its plane is then turned until it contains the surface normals
// along its cut as well as it can (seed §4's natural criterion). Its normal is the limb's
// local axis there. The `pick` command reports it, and an
// end stroke whose plane grazes the limb instead of crossing it falls back on it.

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh_index.h"
#include "selection/plane_cut.h"

namespace sketchbone::selection {

struct LimbSectionOptions {
  int directions = 256;          // plane normals tried over a hemisphere (Fibonacci)
  double max_obliqueness = 0.4;  // cuts more oblique than this (cut_obliqueness) graze the
                                 // surface rather than cross the limb, and are no candidates
  double max_circumference = 0;  // > 0: longer cuts are not walked; 0: the mesh's diagonal
                                 // times pi
  int natural_steps = 12;        // turns of the plane toward the normals' axis (see .cpp)
  double natural_max_obliqueness = 0.6;  // and how oblique a turned cut may be (a cone's
                                         // cross-section is as oblique as its half-angle's sine)
};

struct LimbSection {
  Plane plane;  // through the point; its normal is the local axis (either sign)
  Cut cut;
  double obliqueness = 0;
  double radius = 0;  // circumference / 2 pi
};

/// The shortest closed cut across the limb through p.
/// @return the section, or Error{no_cut} when no plane through p closes around a limb there
Result<LimbSection> limb_section_at(const Mesh& mesh, const SurfacePoint& p,
                                    const LimbSectionOptions& options = {});

}  // namespace sketchbone::selection

namespace sketchbone::selection {

/// The part of a cut the camera sees, as the pixels of a stroke drawn across the limb: the
/// longest run of its points that are the first hit along their own pixel rays, thinned to
/// about one point per step_px. Empty when no point of it is visible.
std::vector<Eigen::Vector2d> visible_stroke(const MeshIndex& index, const Camera& camera,
                                            const Cut& cut, double step_px = 6);

/// What lies under a pixel: the surface point the camera sees there, and the limb's
/// cross-section through it with the stroke across it that the camera would show.
struct PixelPick {
  SurfacePoint surface;
  double distance = 0;                  // along the pixel's ray
  std::optional<LimbSection> section;   // unset where no cut closes around a limb there
  std::string section_error;            // why not, then
  std::vector<Eigen::Vector2d> stroke;  // visible_stroke of the section's cut
};

/// @return the pick, or Error{pixel_misses_mesh}
Result<PixelPick> pick_pixel(const MeshIndex& index, const Camera& camera,
                             const Eigen::Vector2d& pixel, const LimbSectionOptions& options = {},
                             double step_px = 6);

}  // namespace sketchbone::selection
