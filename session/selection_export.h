#pragma once
// A selection written for any mesh viewer: the cut polygons, the skeleton, the geodesic and
// the surface strokes as OBJ polylines, and beside it (same name, .ply) the mesh with the
// region of interest coloured.

#include <string>

#include "core/mesh.h"
#include "selection/selection.h"

namespace sketchbone::session {

/// Writes obj_path and the PLY at ply_path (by default its .ply sibling), both whole or
/// neither: when either cannot be written, the files there before are left as they were.
/// @return ok, or Error{write_failed}
Status save_selection(const Mesh& mesh, const selection::Selection& selection,
                      const std::string& obj_path, const std::string& ply_path = {});

/// The PLY path written beside an OBJ path (same name, .ply).
std::string selection_ply_path(const std::string& obj_path);

}  // namespace sketchbone::session
