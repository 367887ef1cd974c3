#pragma once
// The OpenGL 3.3 core renderer the window and the headless pictures share: the mesh
// smooth-shaded by a head light with its vertex colours (optionally with its wireframe),
// lines on the surface depth-tested with a small offset, the skeleton and its joints over
// everything (it lies inside the limb), and pixel-space strokes on top. Needs a current
// OpenGL 3.3 core context (libepoxy loads the functions).

#include <Eigen/Core>
#include <memory>

#include "core/camera.h"
#include "viewer/scene.h"

namespace sketchbone::viewer {

struct RenderOptions {
  bool wireframe = false;
  Rgb background = colours::kBackground;
};

/// The camera's view and projection matrices (OpenGL conventions), with near and far
/// planes that hold `bounds`.
Eigen::Matrix4f view_matrix(const Camera& camera);
Eigen::Matrix4f projection_matrix(const Camera& camera, const Eigen::AlignedBox3d& bounds);

class Renderer {
 public:
  Renderer();  // compiles the shaders: a context must be current
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Uploads a scene's geometry and overlays (call when they change, not every frame).
  void upload(const Scene& scene);
  /// Uploads only its lines and points (strokes being drawn).
  void upload_overlays(const Scene& scene);
  /// Draws the uploaded scene through `camera` into the bound framebuffer of
  /// camera.width x camera.height pixels.
  void draw(const Camera& camera, const RenderOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sketchbone::viewer
