#pragma once
// The region of interest between two cut loops: the part of the surface, split along the
// two loops' crossed edges, that borders both (the generalised cylinder between them).

#include <vector>

#include "selection/plane_cut.h"

namespace sketchbone::selection {

struct Region {
  std::vector<int> vertices;        // ascending vertex indices
  std::vector<char> vertex_in;      // per vertex
  std::vector<char> face_in;        // per face: at least one corner in the region
  std::size_t beyond_first = 0;     // vertices on the far side of the first loop
  std::size_t beyond_last = 0;      // vertices on the far side of the last loop
};

/// The vertices between loops a and b.
/// @return the region, or Error{overlapping_ends | region_not_separated}
Result<Region> region_between_cuts(const Mesh& mesh, const Cut& a, const Cut& b);

}  // namespace sketchbone::selection
