#include "viewer/offscreen.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <stb_image_write.h>

#include "core/atomic_file.h"

namespace sketchbone::viewer {

Status write_png(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(3 * image.width * image.height))
    return make_error("write_failed", "there is no picture to write to '" + path + "'");
  return write_atomically(path, [&](const std::string& tmp) {
    return stbi_write_png(tmp.c_str(), image.width, image.height, 3, image.rgb.data(),
                          3 * image.width) != 0;
  });
}

struct Offscreen::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::unique_ptr<Renderer> renderer;
  GLuint fbo[2] = {0, 0}, colour[2] = {0, 0}, depth = 0;
  int width = 0, height = 0;

  void release_framebuffers() {
    if (!fbo[0]) return;
    glDeleteFramebuffers(2, fbo);
    glDeleteRenderbuffers(2, colour);
    glDeleteRenderbuffers(1, &depth);
    fbo[0] = fbo[1] = 0;
  }

  // A 4x multisampled framebuffer to draw in and a plain one to read from.
  bool framebuffers(int w, int h) {
    if (w == width && h == height && fbo[0]) return true;
    release_framebuffers();
    width = w;
    height = h;
    glGenFramebuffers(2, fbo);
    glGenRenderbuffers(2, colour);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, colour[0]);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const bool a = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindRenderbuffer(GL_RENDERBUFFER, colour[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo[1]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour[1]);
    const bool b = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    return a && b;
  }

  // The display is not terminated: EGL gives every context of the process the same one.
  ~Impl() {
    if (context == EGL_NO_CONTEXT) return;
    if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      renderer.reset();
      release_framebuffers();
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    } else {
      (void)renderer.release();  // its objects go with the context
    }
    eglDestroyContext(display, context);
  }
};

Result<std::unique_ptr<Offscreen>> Offscreen::create() {
  std::unique_ptr<Offscreen> o(new Offscreen());
  o->impl_ = std::make_unique<Impl>();
  Impl& m = *o->impl_;
  auto fail = [](const std::string& what) {
    return make_error("no_opengl", "cannot draw without a display: " + what +
                                       " (needs EGL with Mesa's surfaceless platform and "
                                       "OpenGL 3.3 core: libegl1, libgl1-mesa-dri)");
  };
  if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
    return fail("EGL has no surfaceless platform");
  m.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (m.display == EGL_NO_DISPLAY || !eglInitialize(m.display, &major, &minor))
    return fail("EGL did not initialise");
  if (!eglBindAPI(EGL_OPENGL_API)) return fail("EGL has no desktop OpenGL");
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  eglChooseConfig(m.display, config_attributes, &config, 1, &configs);
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  m.context = eglCreateContext(m.display, configs > 0 ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT,
                               context_attributes);
  if (m.context == EGL_NO_CONTEXT) return fail("no OpenGL 3.3 core context");
  if (!eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context))
    return fail("the context cannot be made current without a surface");
  try {
    m.renderer = std::make_unique<Renderer>();
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return o;
}

Offscreen::~Offscreen() = default;

Result<Image> Offscreen::draw(const Scene& scene, const Camera& camera,
                              const RenderOptions& options) {
  Impl& m = *impl_;
  if (!eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context))
    return make_error("no_opengl", "the offscreen context cannot be made current");
  GLint max_side = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_side);
  const auto pixels = static_cast<long long>(camera.width) * camera.height;
  if (pixels > kMaxPicturePixels || camera.width > max_side || camera.height > max_side) {
    return make_error(
        "render_too_large",
        "a picture of " + std::to_string(camera.width) + " x " + std::to_string(camera.height) +
            " pixels is larger than sketchbone "
            "draws (at most " +
            std::to_string(kMaxPicturePixels) + " pixels, " + std::to_string(max_side) +
            " a side here): give the camera a smaller width and height");
  }
  if (!m.framebuffers(camera.width, camera.height))
    return make_error("no_opengl", "no framebuffer of " + std::to_string(camera.width) + " x " +
                                       std::to_string(camera.height) + " pixels");
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo[0]);
  m.renderer->upload(scene);
  m.renderer->draw(camera, options);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo[0]);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo[1]);
  glBlitFramebuffer(0, 0, camera.width, camera.height, 0, 0, camera.width, camera.height,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo[1]);
  Image image;
  image.width = camera.width;
  image.height = camera.height;
  std::vector<std::uint8_t> bottom_up(3 * static_cast<std::size_t>(pixels));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, camera.width, camera.height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  glFinish();
  image.rgb.resize(bottom_up.size());
  const std::size_t row = 3 * static_cast<std::size_t>(camera.width);
  for (int y = 0; y < camera.height; ++y)
    std::copy_n(bottom_up.begin() + static_cast<std::ptrdiff_t>((camera.height - 1 - y) * row), row,
                image.rgb.begin() + static_cast<std::ptrdiff_t>(y * row));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return image;
}

Status SessionPictures::render(const session::Session& session, const std::string& path,
                               const std::vector<std::vector<Eigen::Vector2d>>& strokes) {
  if (!context_) {
    auto made = Offscreen::create();
    if (!made.ok()) return made.error();
    context_ = std::move(made).value();
  }
  Scene scene = build_scene(session);
  for (const auto& s : strokes) scene.screen_lines.push_back({Layer::kStroke, s, 3});
  auto image = context_->draw(scene, session.camera());
  if (!image.ok()) return image.error();
  return write_png(*image, path);
}

}  // namespace sketchbone::viewer
