#pragma once
// Procedural test shapes with known axes: closed, manifold, consistently oriented triangle
// meshes at any resolution (a few hundred to over a million faces). Tubes are swept along
// their axis (exact cross-sections); the star and the creature are smooth unions of
// tapered capsules polygonised by marching tetrahedra and projected onto the surface (at a
// few hundred faces, parts thinner than the grid, such as the creature's tail tip, vanish).

#include <string>
#include <vector>

#include "core/mesh.h"

namespace sketchbone {

/// A limb's true axis: a polyline from where it joins the rest of the shape (or its
/// start) to its tip, with the true radius at each axis point.
struct Limb {
  std::string name;
  std::vector<Eigen::Vector3d> axis;
  std::vector<double> radius;

  double length() const;
  /// Point and radius at arc length s from the start (clamped to the axis).
  Eigen::Vector3d point_at(double s) const;
  Eigen::Vector3d tangent_at(double s) const;
  double radius_at(double s) const;
  /// Distance from p to the axis polyline, and the arc length of the closest point.
  double distance_to_axis(const Eigen::Vector3d& p, double* s_closest = nullptr) const;
};

struct Shape {
  std::string name;
  Mesh mesh;
  std::vector<Limb> limbs;
  const Limb* limb(const std::string& limb_name) const;
};

struct ShapeOptions {
  int target_faces = 20000;  // the face count is met within roughly ±30%
};

/// Cylinder of radius r along +y from y = 0 to y = length, flat caps; limb "axis".
Shape make_cylinder(double radius, double length, const ShapeOptions& options = {});
/// Cone along +y: base radius at y = 0 (flat base), apex at y = height; limb "axis"
/// from the base centre to the apex.
Shape make_cone(double base_radius, double height, const ShapeOptions& options = {});
/// Tube of radius r whose axis is a circular arc of the given bend radius and angle in
/// the xy-plane, starting at the origin along +y, with straight ends of length
/// straight; flat caps; limb "axis".
Shape make_bent_tube(double radius, double bend_radius, double bend_angle_deg, double straight,
                     const ShapeOptions& options = {});
/// Cylinder (radius, length along +y) with a smooth bump of the given height on its +z
/// side at mid length; limb "axis" (the cylinder's axis, not the bump's).
Shape make_bump_cylinder(double radius, double length, double bump_height,
                         const ShapeOptions& options = {});
/// Three tapered prongs in the xy-plane from a common centre, 120° apart (prong 0 along
/// +y); limbs "prong0", "prong1", "prong2" from the centre to each tip.
Shape make_star(const ShapeOptions& options = {});
/// A four-legged creature standing on y = 0, facing +x: body, four legs, neck, head and
/// tail. Limbs "front_left_leg", "front_right_leg", "hind_left_leg", "hind_right_leg"
/// (hip to foot), "neck", "tail" (body to tip). The demo's bundled default.
Shape make_creature(const ShapeOptions& options = {});
/// Unit-radius icosphere refined `subdivisions` times (for geodesic tests).
Shape make_sphere(double radius, int subdivisions);

/// The names `{"builtin": NAME}` accepts in a session file.
std::vector<std::string> builtin_shape_names();
/// A shape by name. @return the shape, or Error{unknown_builtin}
Result<Shape> make_builtin(const std::string& name, const ShapeOptions& options = {});

}  // namespace sketchbone
