#pragma once
// The region of interest between two cut loops: the part of the surface, split along the
// two loops' crossed edges, that borders both (the generalised cylinder between them).

#include <vector>

#include "selection/plane_cut.h"

namespace sketchbone::selection {

struct Region {
  std::vector<int> vertices;    // ascending vertex indices
  std::vector<char> vertex_in;  // per vertex
  std::vector<char> face_in;    // per face: at least one corner in the region
  // The parts beyond each loop are explored only until the smaller one is complete: its
  // count is exact, the other's a lower bound. The root of a rig is the larger side.
  std::size_t beyond_first = 0;  // vertices reached on the far side of the first loop
  std::size_t beyond_last = 0;   // vertices reached on the far side of the last loop
  bool first_side_larger = true;
};

/// The vertices between loops a and b. Four floods, one from each side of each loop, grow
/// in turn and merge where they meet; the work stops once the part between the loops is
/// complete and the smaller of the two parts beyond is too, so the cost grows with the
/// region, not with the mesh.
/// @return the region, or Error{overlapping_ends | region_not_separated}
Result<Region> region_between_cuts(const Mesh& mesh, const Cut& a, const Cut& b);

}  // namespace sketchbone::selection
