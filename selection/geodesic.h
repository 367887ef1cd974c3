#pragma once
// Approximate shortest paths on the surface after Kanai and Suzuki [KS00] (seed §5):
// Dijkstra on a graph of Steiner points on the edges, refined selectively in a band of faces
// around the previous path, a few times.

#include <vector>

#include "core/mesh.h"
#include "selection/plane_cut.h"

namespace sketchbone::selection {

/// A path end: a point on the surface and the face(s) it lies in (a point on an edge lies
/// in both of the edge's faces; the second may be invalid).
struct PathEnd {
  Eigen::Vector3d point;
  FaceHandle face;
  FaceHandle other_face;
};

struct GeodesicOptions {
  int initial_steiner = 1;                     // Steiner points per edge in the first pass (the
                                               // edge graph alone can run far from the geodesic)
  std::vector<int> refined_steiner = {4, 10};  // per refinement pass, in the band only
  int band_rings = 3;                          // face rings around the previous path
};

struct SurfacePath {
  std::vector<Eigen::Vector3d> points;  // from the chosen source to the chosen target
  std::vector<FaceHandle> faces;        // per segment: a face that holds it
  double length = 0;
  int source = -1;  // index of the source it starts at
  int target = -1;  // index of the target it ends at
  int passes = 0;
  std::size_t graph_nodes = 0;  // nodes in the last pass
};

/// The shortest path from any source to any target, within the faces of face_mask (all
/// faces when null). @return the path, or Error{no_path}
Result<SurfacePath> shortest_path(const Mesh& mesh, const std::vector<PathEnd>& sources,
                                  const std::vector<PathEnd>& targets,
                                  const std::vector<char>* face_mask = nullptr,
                                  const GeodesicOptions& options = {});

/// The crossing points of a cut as path ends.
std::vector<PathEnd> cut_path_ends(const Mesh& mesh, const Cut& cut);

}  // namespace sketchbone::selection
