#pragma once
// The camera of SESSION_FORMAT.md: OpenGL look-at, perspective (vertical field of view) or
// orthographic (view height), pixels from the top-left corner with v downward.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "core/result.h"
#include "core/rigid_motion.h"

namespace sketchbone {

/// The widest and tallest view a camera may have, in pixels.
inline constexpr int kMaxImageSide = 32768;

struct Camera {
  Eigen::Vector3d eye{0, 0, 5};
  Eigen::Vector3d target{0, 0, 0};
  Eigen::Vector3d up{0, 1, 0};
  double fov_y_deg = 40;    // perspective when ortho_height is 0
  double ortho_height = 0;  // > 0: orthographic, the view is this many world units tall
  int width = 1024;
  int height = 768;
  double near_clip = 0;  // > 0: nothing nearer than this depth is seen: the renderer clips
                         // it away and pixel rays start there

  bool orthographic() const { return ortho_height > 0; }
  double aspect() const { return static_cast<double>(width) / height; }
  /// The same view: every field equal (a stroke's pixels mean the same points).
  friend bool operator==(const Camera&, const Camera&) = default;
};

/// Checks a camera for use: finite numbers in range (a field of view from 0.001° to
/// 179°, 1 to kMaxImageSide pixels a side), eye and target apart, up not along the view
/// direction (both relative to the camera's own scale). @return ok, or Error{invalid_camera}
Status validate_camera(const Camera& camera);

/// Checks a camera for use on a model of this size about this centre: not farther than a
/// million model sizes, an orthographic view from 1e-6 to 1e6 model sizes tall, a near
/// clip within a million model sizes; so every ray it casts starts at a sane place.
/// @return ok, or Error{invalid_camera}
Status validate_camera_for(const Camera& camera, const Eigen::Vector3d& model_centre,
                           double model_size);

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit
};

/// Camera frame: right (s), up (u), forward (f) unit vectors, as gluLookAt builds them.
struct CameraFrame {
  Eigen::Vector3d right, up, forward;
};
CameraFrame camera_frame(const Camera& camera);

/// World point to camera space (the camera looks down its -z axis).
Eigen::Vector3d to_camera_space(const Camera& camera, const Eigen::Vector3d& world);

/// World point to pixel (u right, v down); nullopt behind a perspective camera.
std::optional<Eigen::Vector2d> project_to_pixel(const Camera& camera, const Eigen::Vector3d& world);

/// Depth along the view direction (positive in front of the camera).
double view_depth(const Camera& camera, const Eigen::Vector3d& world);

/// The camera turned by `turn` about `pivot` (eye, target and up go round with it).
Camera turned_about(const Camera& camera, const Eigen::Vector3d& pivot,
                    const Eigen::Quaterniond& turn);

/// The camera moved by a rigid motion (eye, target and up with it): it sees m(x) where
/// `camera` sees x. A nested chain is fitted in its parent bone's rest frame through
/// moved_by(camera, inverse(parent's motion)).
Camera moved_by(const Camera& camera, const RigidMotion& m);

/// The ray through a pixel: from the eye (perspective) or from the view plane through the
/// eye (orthographic), pointing into the scene; with a near clip, from where it crosses it.
Ray pixel_ray(const Camera& camera, const Eigen::Vector2d& pixel);

}  // namespace sketchbone
