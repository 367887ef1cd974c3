#include "core/camera.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/numeric.h"

namespace sketchbone {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

Error bad_camera(const std::string& why) {
  return make_error("invalid_camera", "the camera is unusable: " + why);
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

}  // namespace

Status validate_camera(const Camera& c) {
  if (!c.eye.allFinite() || !c.target.allFinite() || !c.up.allFinite())
    return bad_camera("eye, target and up must be finite numbers");
  constexpr double kMaxCoordinate = 1e15;
  if (c.eye.cwiseAbs().maxCoeff() > kMaxCoordinate ||
      c.target.cwiseAbs().maxCoeff() > kMaxCoordinate ||
      c.up.cwiseAbs().maxCoeff() > kMaxCoordinate)
    return bad_camera("eye, target and up must lie within 1e15 of the origin");
  if (!std::isfinite(c.fov_y_deg) || !std::isfinite(c.ortho_height))
    return bad_camera("fov_y_deg and ortho_height must be finite numbers");
  const Vector3d f = c.target - c.eye;
  const double scale = std::max(c.eye.norm(), c.target.norm());
  if (!(f.norm() > 1e-12 * scale)) return bad_camera("eye and target coincide");
  if (!(c.up.norm() > 0) || f.normalized().cross(c.up.normalized()).norm() < 1e-9)
    return bad_camera("up must not be zero or parallel to the view direction");
  if (c.width <= 0 || c.height <= 0 || c.width > kMaxImageSide || c.height > kMaxImageSide)
    return bad_camera("width and height must be 1 to " + std::to_string(kMaxImageSide) + " pixels");
  if (c.ortho_height < 0) return bad_camera("ortho_height must be positive");
  if (!std::isfinite(c.near_clip) || c.near_clip < 0)
    return bad_camera("near_clip must be a finite depth, 0 or more");
  if (!c.orthographic() && !(c.fov_y_deg >= 1e-3 && c.fov_y_deg <= 179))
    return bad_camera("fov_y_deg must lie from 0.001 to 179 degrees");
  return ok_status();
}

Status validate_camera_for(const Camera& c, const Vector3d& centre, double size) {
  if (auto ok = validate_camera(c); !ok.ok()) return ok;
  if (!(size > 0)) return ok_status();
  const double reach = 1e6 * size;
  const double distance = (c.eye - centre).norm();
  if (!(distance <= reach))
    return bad_camera("the eye is " + number(distance / size) +
                      " model sizes from the model, more than a million: move it closer");
  if (c.orthographic() && !(c.ortho_height >= 1e-6 * size && c.ortho_height <= reach))
    return bad_camera("ortho_height is " + number(c.ortho_height / size) +
                      " model sizes; a view from 1e-06 to 1e+06 model sizes tall shows it");
  if (!(c.near_clip <= distance + reach))
    return bad_camera("near_clip lies " + number(c.near_clip / size) +
                      " model sizes away, far beyond the model");
  return ok_status();
}

CameraFrame camera_frame(const Camera& c) {
  const Vector3d f = (c.target - c.eye).normalized();
  const Vector3d s = f.cross(c.up).normalized();
  const Vector3d u = s.cross(f);
  return {s, u, f};
}

Vector3d to_camera_space(const Camera& c, const Vector3d& world) {
  const CameraFrame fr = camera_frame(c);
  const Vector3d d = world - c.eye;
  return {fr.right.dot(d), fr.up.dot(d), -fr.forward.dot(d)};
}

double view_depth(const Camera& c, const Vector3d& world) { return -to_camera_space(c, world).z(); }

std::optional<Vector2d> project_to_pixel(const Camera& c, const Vector3d& world) {
  const Vector3d cs = to_camera_space(c, world);
  double x = 0, y = 0;
  if (c.orthographic()) {
    const double half_h = 0.5 * c.ortho_height;
    x = cs.x() / (half_h * c.aspect());
    y = cs.y() / half_h;
  } else {
    if (cs.z() >= 0) return std::nullopt;
    const double f = 1.0 / std::tan(0.5 * c.fov_y_deg * kDeg);
    x = (f / c.aspect()) * cs.x() / -cs.z();
    y = f * cs.y() / -cs.z();
  }
  return Vector2d((x + 1) / 2 * c.width, (1 - y) / 2 * c.height);
}

Ray pixel_ray(const Camera& c, const Vector2d& pixel) {
  const CameraFrame fr = camera_frame(c);
  const double x = 2 * pixel.x() / c.width - 1;
  const double y = 1 - 2 * pixel.y() / c.height;
  if (c.orthographic()) {
    const double half_h = 0.5 * c.ortho_height;
    const Vector3d origin = c.eye + x * half_h * c.aspect() * fr.right + y * half_h * fr.up;
    return {origin + c.near_clip * fr.forward, fr.forward};
  }
  const double f = 1.0 / std::tan(0.5 * c.fov_y_deg * kDeg);
  const Vector3d dir =
      (fr.forward + (x * c.aspect() / f) * fr.right + (y / f) * fr.up).normalized();
  return {c.eye + (c.near_clip / dir.dot(fr.forward)) * dir, dir};
}

Camera turned_about(const Camera& camera, const Eigen::Vector3d& pivot,
                    const Eigen::Quaterniond& turn) {
  Camera c = camera;
  c.target = pivot + turn * (camera.target - pivot);
  c.eye = pivot + turn * (camera.eye - pivot);
  c.up = turn * camera.up;
  return c;
}

Camera moved_by(const Camera& camera, const RigidMotion& m) {
  Camera c = camera;
  c.eye = m.apply(camera.eye);
  c.target = m.apply(camera.target);
  c.up = m.turn(camera.up);
  return c;
}

}  // namespace sketchbone
