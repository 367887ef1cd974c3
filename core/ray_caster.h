#pragma once
// Nearest-hit ray casting against the mesh through Embree's BVH (no loop over faces).

#include <memory>
#include <optional>
#include <string>

#include "core/bvh.h"
#include "core/camera.h"
#include "core/mesh.h"

namespace sketchbone {

struct RayHit {
  FaceHandle face;
  Eigen::Vector3d barycentric;  // weights of the face's vertices in fv_range order
  Eigen::Vector3d point;        // on the face, from the barycentric weights (double precision)
  double distance = 0;          // along the ray (Embree's single-precision t: a ray cast on
                                // from just beyond it passes this face)
};

/// The ray caster's library and version ("Embree 3.13.5").
std::string ray_caster_version();

class RayCaster {
 public:
  /// Builds the acceleration structure over the mesh's current positions on `device`. The
  /// mesh must outlive the caster. @return the caster, or Error{ray_caster_failed}
  static Result<RayCaster> build(const Mesh& mesh, const BvhDevice& device);

  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  ~RayCaster();

  /// The nearest hit along the ray beyond t_min, or nullopt when it misses (or is not a
  /// ray Embree can cast: a NaN, an origin past 1e18, no direction).
  std::optional<RayHit> intersect(const Ray& ray, double t_min = 0) const;

  /// Updates after the mesh's positions changed (same connectivity): the tree is refitted,
  /// not built again (its boxes grow to the moved faces; a refitted tree over a very
  /// different shape is slower to cast, never wrong).
  Status refit();

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sketchbone
