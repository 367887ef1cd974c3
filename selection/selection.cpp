#include "selection/selection.h"

namespace sketchbone::selection {

Selection moved_by(const Selection& selection, const RigidMotion& m) {
  Selection s = selection;
  for (auto& stroke : s.surface_strokes)
    for (auto& p : stroke) p = m.apply(p);
  if (s.geodesic)
    for (auto& p : s.geodesic->points) p = m.apply(p);
  for (auto& plane : s.planes) {
    plane.point = m.apply(plane.point);
    plane.normal = m.turn(plane.normal);
  }
  for (auto& cut : s.cuts) {
    for (auto& p : cut.polygon) p = m.apply(p);
    for (auto& n : cut.point_normals) n = m.turn(n);
    for (auto& n : cut.segment_normals) n = m.turn(n);
    cut.centroid = m.apply(cut.centroid);
    cut.centre = m.apply(cut.centre);
  }
  for (auto& p : s.skeleton) p = m.apply(p);
  return s;
}

}  // namespace sketchbone::selection
