#pragma once
// The cut of a plane through the mesh at an anchor (seed §4.1): the connected polygon where
// the plane meets the surface through the anchor's face, found by walking half-edges, so
// that its cost grows with the cut, not with the mesh.

#include <vector>

#include "core/mesh.h"

namespace sketchbone::selection {

struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p - point); }
};

struct Cut {
  std::vector<Eigen::Vector3d> polygon;          // crossing points in order, counter-clockwise
                                                 // seen from the side the normal points to
  std::vector<HalfedgeHandle> crossed;           // per polygon point: the crossed half-edge
                                                 // (from its non-negative to its negative side)
  std::vector<Eigen::Vector3d> point_normals;    // per polygon point: interpolated vertex normal
  std::vector<Eigen::Vector3d> segment_normals;  // per segment i -> i+1 (closing one included
                                                 // when closed): mean of its end normals
  std::vector<double> segment_lengths;
  bool closed = false;  // false: the walk reached a hole on both sides
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // area centroid
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // the skeleton's point: the centroid,
                                                       // or where that falls outside a
                                                       // bent cut, the middle of the cut's
                                                       // span across its narrow side there
  double circumference = 0;  // length of the polygon (open: without chord)
  double area = 0;           // enclosed area (open: closed by its chord)
  double form_factor = 0;    // 4 pi A / P^2, 1 for a circle
};

struct CutOptions {
  double max_circumference = 0;                  // > 0: give up (cut_too_long) beyond this length
  std::size_t max_points = 0;                    // > 0: give up beyond this many crossings
  const std::vector<char>* face_mask = nullptr;  // when set: faces the cut may cross (1);
                                                 // entering another gives cut_leaves_region
  int search_rings = 3;                          // rings around the anchor's face searched when
                                                 // the plane misses it (it passes a corner)
};

/// The loop where the plane meets the mesh through the anchor (a point of the plane on or
/// next to the face). Vertices on the plane count as on its positive side (symbolic
/// perturbation), so planes through vertices and along edges need no special case.
/// @return the cut, or Error{no_cut | cut_too_long | cut_leaves_region}
Result<Cut> cut_mesh(const Mesh& mesh, const Plane& plane, FaceHandle anchor_face,
                     const Eigen::Vector3d& anchor, const CutOptions& options = {});

/// Recomputes the descriptors (centroid, circumference, area, form factor, segment lengths
/// and normals) of a polygon lying in the plane.
/// @return the signed area: positive when the polygon runs counter-clockwise about the normal
double describe_cut(const Plane& plane, Cut& cut);

/// How far the cut runs along the surface rather than across it: the length-weighted mean
/// of |surface normal . plane normal| over its segments. About 0 for a limb's cross-section
/// (the surface normals lie in the plane; a taper of t degrees gives sin t), near 1 for a
/// plane that grazes the surface and cuts a small cap off it.
double cut_obliqueness(const Plane& plane, const Cut& cut);

/// Turns the plane's normal around and the cut with it (order, crossed half-edges).
void flip_cut(const Mesh& mesh, Plane& plane, Cut& cut);

/// An orthonormal basis (u, v) of the plane with u x v = normal.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& normal);

}  // namespace sketchbone::selection
