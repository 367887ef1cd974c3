#include "core/camera.h"

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

TEST(Camera, ProjectionFollowsTheSessionFormat) {
  Camera c;
  c.eye = Vector3d(1, 2, 5);
  c.target = Vector3d(0.5, 1, 0);
  c.up = Vector3d(0, 1, 0);
  c.fov_y_deg = 40;
  c.width = 800;
  c.height = 600;
  // The format's formula, written out independently.
  const Vector3d f = (c.target - c.eye).normalized(), s = f.cross(c.up).normalized(),
                 u = s.cross(f);
  const Vector3d world(0.2, 1.3, -0.4);
  const Vector3d d = world - c.eye;
  const Vector3d cs(s.dot(d), u.dot(d), -f.dot(d));
  const double fy = 1 / std::tan(20 * std::numbers::pi / 180), aspect = 800.0 / 600;
  const double x = (fy / aspect) * cs.x() / -cs.z(), y = fy * cs.y() / -cs.z();
  const auto px = project_to_pixel(c, world);
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), (x + 1) / 2 * 800, 1e-9);
  EXPECT_NEAR(px->y(), (1 - y) / 2 * 600, 1e-9);
  // The target is at the centre; points up on screen have smaller v.
  EXPECT_NEAR((*project_to_pixel(c, c.target) - Eigen::Vector2d(400, 300)).norm(), 0, 1e-9);
  EXPECT_LT(project_to_pixel(c, c.target + u * 0.1)->y(), 300);
  EXPECT_GT(project_to_pixel(c, c.target + s * 0.1)->x(), 400);
  EXPECT_FALSE(project_to_pixel(c, c.eye - f));  // behind
}

// A camera looking down at the origin from aside, perspective (ortho 0) or orthographic.
Camera oblique_camera(double ortho) {
  Camera c;
  c.eye = Vector3d(-2, 3, 4);
  c.target = Vector3d(0.3, 0.2, -0.1);
  c.ortho_height = ortho;
  c.width = 640;
  c.height = 480;
  return c;
}

TEST(Camera, PixelRaysPassThroughWhatProjectsThere) {
  for (double ortho : {0.0, 3.0}) {
    const Camera c = oblique_camera(ortho);
    for (const Vector3d& p : {Vector3d(0, 0, 0), Vector3d(1, -1, 0.5), Vector3d(-0.7, 0.4, 0.2)}) {
      const auto px = project_to_pixel(c, p);
      ASSERT_TRUE(px);
      const auto ray = pixel_ray(c, *px);
      const Vector3d to_p = p - ray.origin;
      EXPECT_NEAR((to_p - to_p.dot(ray.direction) * ray.direction).norm(), 0, 1e-9) << ortho;
      EXPECT_GT(to_p.dot(ray.direction), 0);
    }
  }
}

TEST(Camera, OrthographicViewIsOrthoHeightTall) {
  Camera c;
  c.eye = Vector3d(0, 0, 5);
  c.ortho_height = 2;
  c.width = 400;
  c.height = 200;
  EXPECT_NEAR(project_to_pixel(c, Vector3d(0, 1, 0))->y(), 0, 1e-9);     // top edge
  EXPECT_NEAR(project_to_pixel(c, Vector3d(2, 0, -7))->x(), 400, 1e-9);  // right edge, any depth
}

TEST(Camera, InvalidCamerasAreRefused) {
  auto code = [](auto change) {
    Camera c;
    change(c);
    auto s = validate_camera(c);
    return s.ok() ? std::string("ok") : s.error().code;
  };
  EXPECT_EQ(code([](Camera&) {}), "ok");
  EXPECT_EQ(code([](Camera& c) { c.target = c.eye; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.up = c.target - c.eye; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.width = 0; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.fov_y_deg = 180; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.eye.x() = std::nan(""); }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.ortho_height = -1; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.near_clip = -0.5; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.near_clip = std::nan(""); }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.near_clip = 2; }), "ok");
  // Numbers in range: no wrapped sizes, no field of view that sees nothing or everything,
  // no eye beyond where a ray can start.
  EXPECT_EQ(code([](Camera& c) { c.width = kMaxImageSide + 1; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.fov_y_deg = 1e-300; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.fov_y_deg = 179.5; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.eye.z() = 1e300; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.target.y() = -1e16; }), "invalid_camera");
  // The eye-target tolerance is relative: a correct camera on a model 1e-30 across is one.
  EXPECT_EQ(code([](Camera& c) {
              c.eye = Vector3d(0, 0, 5e-30);
              c.target = Vector3d(0, 0, 0);
            }),
            "ok");
}

// Against the model's size: a camera too far, an orthographic view too large or small, a
// near clip far beyond the model are refused before any ray starts out there.
TEST(Camera, CamerasAreCheckedAgainstTheModelsSize) {
  const Vector3d centre(0, 1, 0);
  const double size = 2.1;
  auto code = [&](auto change) {
    Camera c;
    c.target = centre;
    change(c);
    auto s = validate_camera_for(c, centre, size);
    return s.ok() ? std::string("ok") : s.error().code;
  };
  EXPECT_EQ(code([](Camera&) {}), "ok");
  EXPECT_EQ(code([](Camera& c) { c.eye = Vector3d(0, 1, 1e6); }), "ok");  // a telephoto view
  EXPECT_EQ(code([](Camera& c) { c.eye = Vector3d(0, 1, 1e7); }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.ortho_height = 1e308; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.ortho_height = 1e-300; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.ortho_height = 3; }), "ok");
  EXPECT_EQ(code([](Camera& c) { c.near_clip = 1e20; }), "invalid_camera");
  EXPECT_EQ(code([](Camera& c) { c.near_clip = 100; }), "ok");  // beyond the model: sees nothing
}

// With a near clip, a pixel's ray starts where it crosses the clip (so what lies nearer is
// neither drawn nor hit), along the same line through the same pixel.
TEST(Camera, ANearClipStartsPixelRaysAtItsDepth) {
  for (double ortho : {0.0, 3.0}) {
    const Camera c = oblique_camera(ortho);
    Camera clipped = c;
    clipped.near_clip = 2.5;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(320, 240), Eigen::Vector2d(30, 460)}) {
      const auto open = pixel_ray(c, px), ray = pixel_ray(clipped, px);
      EXPECT_NEAR(view_depth(c, ray.origin), 2.5, 1e-9) << ortho;
      EXPECT_NEAR((ray.direction - open.direction).norm(), 0, 1e-12) << ortho;
      const Vector3d off = ray.origin - open.origin;
      EXPECT_NEAR((off - off.dot(open.direction) * open.direction).norm(), 0, 1e-9) << ortho;
      EXPECT_NEAR((*project_to_pixel(c, ray.origin + ray.direction) - px).norm(), 0, 1e-6);
    }
  }
}

}  // namespace
}  // namespace sketchbone::testing
