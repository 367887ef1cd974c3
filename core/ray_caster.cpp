#include "core/ray_caster.h"

#include <algorithm>

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include "core/embree_device.h"

namespace sketchbone {

std::string ray_caster_version() { return std::string("Embree ") + RTC_VERSION_STRING; }

struct RayCaster::Impl {
  const Mesh* mesh = nullptr;
  BvhDevice device;  // kept alive while the scene is
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;
  std::vector<VertexHandle> corners;  // 3 per face, in fv_range order
  // Embree works in single precision: positions and rays are given to it about the
  // mesh's centre, so a mesh far from the origin keeps its detail.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  explicit Impl(BvhDevice d) : device(std::move(d)) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (geometry) rtcReleaseGeometry(geometry);
  }

  bool upload_positions() {
    auto* v = static_cast<float*>(rtcGetGeometryBufferData(geometry, RTC_BUFFER_TYPE_VERTEX, 0));
    if (!v) return false;
    for (auto vh : mesh->vertices()) {
      const auto& p = mesh->point(vh);
      for (int k = 0; k < 3; ++k) v[3 * vh.idx() + k] = static_cast<float>(p[k] - origin[k]);
    }
    rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geometry);
    rtcCommitScene(scene);
    return rtcGetDeviceError(device.impl().device) == RTC_ERROR_NONE;
  }
};

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;
RayCaster::~RayCaster() = default;

Result<RayCaster> RayCaster::build(const Mesh& mesh, const BvhDevice& device) {
  auto impl = std::make_unique<Impl>(device);
  impl->mesh = &mesh;
  if (mesh.n_vertices() > 0) impl->origin = bounding_box(mesh).center();
  auto fail = [](const char* what) {
    return make_error("ray_caster_failed",
                      std::string("building the ray-casting structure failed: ") + what);
  };
  RTCDevice d = device.impl().device;
  impl->scene = rtcNewScene(d);
  // Watertight: a ray through an edge or a vertex never slips between its faces.
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
  impl->geometry = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads up to 16 bytes past the last vertex; one spare vertex keeps it in bounds.
  float* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(impl->geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                              3 * sizeof(float), mesh.n_vertices() + 1));
  unsigned* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(impl->geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.n_faces()));
  if (!vertices || !indices) return fail("out of memory");
  vertices[3 * mesh.n_vertices()] = vertices[3 * mesh.n_vertices() + 1] =
      vertices[3 * mesh.n_vertices() + 2] = 0;
  impl->corners.reserve(3 * mesh.n_faces());
  for (auto f : mesh.faces()) {
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      indices[3 * f.idx() + k++] = static_cast<unsigned>(v.idx());
      impl->corners.push_back(v);
    }
  }
  rtcSetGeometryBuildQuality(impl->geometry, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometry(impl->scene, impl->geometry);
  if (!impl->upload_positions()) return fail("Embree reported an error");
  return RayCaster(std::move(impl));
}

Status RayCaster::refit() {
  // The tree's boxes refitted to the new positions, not built again: Embree refits a
  // geometry of refit quality in a two-level scene (the scene's low build quality; the
  // first refit builds that scene once). The faces' grouping stays; the hits stay exact
  // (found again in double precision).
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_LOW);
  rtcSetGeometryBuildQuality(impl_->geometry, RTC_BUILD_QUALITY_REFIT);
  if (!impl_->upload_positions())
    return make_error("ray_caster_failed", "updating the ray-casting structure failed");
  return ok_status();
}

std::optional<RayHit> RayCaster::intersect(const Ray& ray, double t_min) const {
  // Embree takes single-precision rays and asserts they are sane: every ray is checked
  // here, and one that is not (a NaN, an origin beyond float's comfortable range, no
  // direction) hits nothing.
  constexpr double kMaxOrigin = 1e18;
  const Eigen::Vector3d origin = ray.origin - impl_->origin;
  if (!origin.allFinite() || !ray.direction.allFinite() || !std::isfinite(t_min) || t_min < 0 ||
      origin.cwiseAbs().maxCoeff() > kMaxOrigin || !(ray.direction.squaredNorm() > 1e-30) ||
      ray.direction.cwiseAbs().maxCoeff() > kMaxOrigin)
    return std::nullopt;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(ray.direction.x());
  rh.ray.dir_y = static_cast<float>(ray.direction.y());
  rh.ray.dir_z = static_cast<float>(ray.direction.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.face = FaceHandle(static_cast<int>(rh.hit.primID));
  const auto* c = &impl_->corners[3 * rh.hit.primID];
  const Eigen::Vector3d a = position(*impl_->mesh, c[0]), b = position(*impl_->mesh, c[1]),
                        d = position(*impl_->mesh, c[2]);
  // Embree found the face in single precision, relative to the caster's origin; where it
  // is hit is found again in double precision (Möller–Trumbore), so that a hit does not
  // depend on the float rounding of the rest of the mesh (a posed limb elsewhere moves the
  // origin). Where the ray grazes the face, Embree's barycentrics stand.
  double u = rh.hit.u, v = rh.hit.v;
  const Eigen::Vector3d e1 = b - a, e2 = d - a, p = ray.direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) > 1e-12 * e1.norm() * e2.norm() * ray.direction.norm()) {
    const Eigen::Vector3d s = ray.origin - a, q = s.cross(e1);
    const double du = s.dot(p) / det, dv = ray.direction.dot(q) / det;
    // Keep it on the face (Embree's hit is; rounding may put an edge hit a hair outside).
    u = std::clamp(du, 0.0, 1.0);
    v = std::clamp(dv, 0.0, 1.0 - u);
  }
  hit.barycentric = Eigen::Vector3d(1 - u - v, u, v);
  hit.point = hit.barycentric[0] * a + hit.barycentric[1] * b + hit.barycentric[2] * d;
  hit.distance = rh.ray.tfar;  // Embree's: a ray cast on from just beyond it passes this face
  return hit;
}

}  // namespace sketchbone
