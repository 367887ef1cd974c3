#include "core/bvh.h"

#include <cmath>
#include <limits>

#include "core/embree_device.h"

namespace sketchbone {

Result<BvhDevice> BvhDevice::create() {
  auto impl = std::make_shared<Impl>();
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) return make_error("ray_caster_failed", "no Embree device");
  return BvhDevice(std::move(impl));
}

struct BoxTree::Impl {
  BvhDevice device;  // kept alive while the scene is
  RTCScene scene = nullptr;
  std::vector<Eigen::AlignedBox3f> boxes;
  explicit Impl(BvhDevice d) : device(std::move(d)) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

namespace {

// The float box that contains the double one: each bound rounded outward.
Eigen::AlignedBox3f outward(const Eigen::AlignedBox3d& box) {
  Eigen::Vector3f lo, hi;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::nextafter(static_cast<float>(box.min()[k]), -kInf);
    hi[k] = std::nextafter(static_cast<float>(box.max()[k]), kInf);
  }
  return {lo, hi};
}

void box_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* boxes = static_cast<const std::vector<Eigen::AlignedBox3f>*>(args->geometryUserPtr);
  const auto& b = (*boxes)[args->primID];
  args->bounds_o->lower_x = b.min().x();
  args->bounds_o->lower_y = b.min().y();
  args->bounds_o->lower_z = b.min().z();
  args->bounds_o->upper_x = b.max().x();
  args->bounds_o->upper_y = b.max().y();
  args->bounds_o->upper_z = b.max().z();
}

struct Collision {
  const std::vector<Eigen::AlignedBox3f>* a;
  const std::vector<Eigen::AlignedBox3f>* b;
  bool same;  // a tree with itself
  const OverlapVisitor* visit;
};

// Embree reports the primitives of leaves whose bounds overlap: the pairs whose own boxes
// do are kept.
void collided(void* user, RTCCollision* collisions, unsigned int count) {
  const auto& c = *static_cast<const Collision*>(user);
  std::vector<std::pair<int, int>> batch;
  batch.reserve(count);
  for (unsigned int k = 0; k < count; ++k) {
    const unsigned i = collisions[k].primID0, j = collisions[k].primID1;
    if (c.same && i == j) continue;
    if ((*c.a)[i].intersects((*c.b)[j])) batch.emplace_back(static_cast<int>(i), static_cast<int>(j));
  }
  if (!batch.empty()) (*c.visit)(batch);
}

}  // namespace

BoxTree::BoxTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BoxTree::BoxTree(BoxTree&&) noexcept = default;
BoxTree& BoxTree::operator=(BoxTree&&) noexcept = default;
BoxTree::~BoxTree() = default;

std::size_t BoxTree::size() const { return impl_->boxes.size(); }

Result<BoxTree> BoxTree::build(const BvhDevice& device,
                               const std::vector<Eigen::AlignedBox3d>& boxes) {
  auto impl = std::make_unique<Impl>(device);
  impl->boxes.reserve(boxes.size());
  for (const auto& b : boxes) impl->boxes.push_back(outward(b));
  RTCDevice d = device.impl().device;
  impl->scene = rtcNewScene(d);
  // The trees are rebuilt each pose: a quick build beats a tight one.
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_LOW);
  RTCGeometry geometry = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geometry, static_cast<unsigned int>(impl->boxes.size()));
  rtcSetGeometryUserData(geometry, &impl->boxes);
  rtcSetGeometryBoundsFunction(geometry, box_bounds, &impl->boxes);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl->scene);
  if (rtcGetDeviceError(d) != RTC_ERROR_NONE)
    return make_error("ray_caster_failed", "building a box tree failed: Embree reported an error");
  return BoxTree(std::move(impl));
}

void overlapping_boxes(const BoxTree& a, const BoxTree& b, const OverlapVisitor& visit) {
  if (a.size() == 0 || b.size() == 0) return;
  Collision c{&a.impl_->boxes, &b.impl_->boxes, &a == &b, &visit};
  rtcCollide(a.impl_->scene, b.impl_->scene, collided, &c);
}

}  // namespace sketchbone
