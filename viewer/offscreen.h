#pragma once
// Pictures without a display: an OpenGL 3.3 core context on EGL's surfaceless platform
// (Mesa; software rendering with llvmpipe where there is no GPU), a multisampled
// framebuffer, the same renderer as the window, and PNG files written whole or not at all.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "session/session.h"
#include "viewer/renderer.h"

namespace sketchbone::viewer {

/// The largest picture drawn: 4096 x 4096 pixels (a multisampled framebuffer of it takes
/// about 0.5 GB of memory with software rendering).
inline constexpr long long kMaxPicturePixels = 4096LL * 4096;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top first
};

/// Writes an image as PNG, atomically. @return ok, or Error{write_failed}
Status write_png(const Image& image, const std::string& path);

/// An offscreen context with its renderer; one per thread that draws.
class Offscreen {
 public:
  /// @return the context, or Error{no_opengl} when EGL or OpenGL 3.3 core is unavailable
  static Result<std::unique_ptr<Offscreen>> create();
  ~Offscreen();
  Offscreen(const Offscreen&) = delete;
  Offscreen& operator=(const Offscreen&) = delete;

  /// Draws the scene through the camera.
  /// @return the picture, or Error{no_opengl | render_too_large}
  Result<Image> draw(const Scene& scene, const Camera& camera, const RenderOptions& options = {});

 private:
  Offscreen() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Pictures of a session's current view — mesh, strokes, cuts, skeleton, ROI,
/// intersections — as PNG files (the `render` step). The offscreen context is made for the
/// first and kept; one per thread that draws.
class SessionPictures {
 public:
  /// `strokes` (pixels of the session's camera) are drawn over it too, in the strokes'
  /// colour. @return ok, or Error{no_opengl | write_failed}
  Status render(const session::Session& session, const std::string& path,
                const std::vector<std::vector<Eigen::Vector2d>>& strokes = {});

 private:
  std::unique_ptr<Offscreen> context_;
};

}  // namespace sketchbone::viewer
