#include "viewer/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/numeric.h"

namespace sketchbone::viewer {

using Eigen::Matrix4f;
using Eigen::Vector3d;
using Eigen::Vector3f;

Matrix4f view_matrix(const Camera& camera) {
  const auto f = camera_frame(camera);
  Matrix4f m = Matrix4f::Identity();
  m.block<1, 3>(0, 0) = f.right.cast<float>().transpose();
  m.block<1, 3>(1, 0) = f.up.cast<float>().transpose();
  m.block<1, 3>(2, 0) = -f.forward.cast<float>().transpose();
  m(0, 3) = static_cast<float>(-f.right.dot(camera.eye));
  m(1, 3) = static_cast<float>(-f.up.dot(camera.eye));
  m(2, 3) = static_cast<float>(f.forward.dot(camera.eye));
  return m;
}

Matrix4f projection_matrix(const Camera& camera, const Eigen::AlignedBox3d& bounds) {
  const Vector3d forward = camera_frame(camera).forward;
  double lo = 1e300, hi = -1e300;
  if (bounds.isEmpty()) {
    lo = 0.01;
    hi = 100;
  } else {
    for (int k = 0; k < 8; ++k) {
      const double d =
          forward.dot(bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - camera.eye);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  const double span = std::max(hi - lo, 1e-6);
  const double far_plane = std::max(hi + 0.05 * span, 2 * camera.near_clip);
  const double near_plane = std::max({lo - 0.05 * span, far_plane * 1e-4, camera.near_clip});
  const double aspect = camera.aspect();
  Matrix4f p = Matrix4f::Zero();
  const auto n = static_cast<float>(near_plane), f = static_cast<float>(far_plane);
  if (camera.orthographic()) {
    const double half_h = 0.5 * camera.ortho_height;
    p(0, 0) = static_cast<float>(1 / (half_h * aspect));
    p(1, 1) = static_cast<float>(1 / half_h);
    p(2, 2) = -2 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1;
  } else {
    const double focal = 1 / std::tan(0.5 * camera.fov_y_deg * kDeg);
    p(0, 0) = static_cast<float>(focal / aspect);
    p(1, 1) = static_cast<float>(focal);
    p(2, 2) = (f + n) / (n - f);
    p(2, 3) = 2 * f * n / (n - f);
    p(3, 2) = -1;
  }
  return p;
}

namespace {

constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
uniform mat4 view;
uniform mat4 projection;
out vec3 view_normal;
out vec3 view_position;
out vec3 base_colour;
void main() {
  vec4 p = view * vec4(position, 1.0);
  view_position = p.xyz;
  view_normal = mat3(view) * normal;
  base_colour = colour;
  gl_Position = projection * p;
}
)";

// A head light, both sides lit (meshes with holes show their inside).
constexpr const char* kMeshFragment = R"(#version 330 core
in vec3 view_normal;
in vec3 view_position;
in vec3 base_colour;
uniform int flat_colour;
uniform vec3 line_colour;
out vec4 colour;
void main() {
  if (flat_colour == 1) { colour = vec4(line_colour, 1.0); return; }
  vec3 n = normalize(view_normal);
  vec3 v = normalize(-view_position);
  float d = abs(dot(n, v));
  float s = pow(d, 40.0) * 0.15;
  colour = vec4(base_colour * (0.28 + 0.72 * d) + vec3(s), 1.0);
}
)";

constexpr const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
void main() { gl_Position = view_projection * vec4(position, 1.0); }
)";

// Each segment widened to a quad of `width` pixels on the screen, pulled a little toward
// the eye so that lines on the surface win against it.
constexpr const char* kLineGeometry = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 viewport;
uniform float width;
uniform float depth_pull;
void main() {
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  if (a.w <= 0.0 || b.w <= 0.0) return;
  vec2 sa = a.xy / a.w * viewport, sb = b.xy / b.w * viewport;
  vec2 d = sb - sa;
  if (length(d) < 1e-6) d = vec2(1.0, 0.0);
  vec2 n = normalize(vec2(-d.y, d.x)) * width;
  vec2 oa = n / viewport * a.w, ob = n / viewport * b.w;
  float za = a.z - depth_pull * a.w, zb = b.z - depth_pull * b.w;
  gl_Position = vec4(a.xy + oa, za, a.w); EmitVertex();
  gl_Position = vec4(a.xy - oa, za, a.w); EmitVertex();
  gl_Position = vec4(b.xy + ob, zb, b.w); EmitVertex();
  gl_Position = vec4(b.xy - ob, zb, b.w); EmitVertex();
  EndPrimitive();
}
)";

constexpr const char* kLineFragment = R"(#version 330 core
uniform vec3 line_colour;
out vec4 colour;
void main() { colour = vec4(line_colour, 1.0); }
)";

constexpr const char* kPointFragment = R"(#version 330 core
uniform vec3 line_colour;
out vec4 colour;
void main() {
  vec2 c = gl_PointCoord * 2.0 - 1.0;
  if (dot(c, c) > 1.0) discard;
  colour = vec4(line_colour, 1.0);
}
)";

GLuint compile(GLenum kind, const char* source) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader: ") + log);
  }
  return s;
}

GLuint link(std::initializer_list<std::pair<GLenum, const char*>> stages) {
  const GLuint p = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [kind, source] : stages) {
    shaders.push_back(compile(kind, source));
    glAttachShader(p, shaders.back());
  }
  glLinkProgram(p);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("program: ") + log);
  }
  return p;
}

struct Batch {  // a run of segments (GL_LINES) or points in one buffer
  GLint first = 0;
  GLsizei count = 0;
  Rgb colour{};
  float width = 1;
  bool on_top = false;  // drawn over everything
  bool screen = false;  // positions are already in clip space
};

}  // namespace

struct Renderer::Impl {
  GLuint mesh_program = 0, line_program = 0, point_program = 0;
  GLuint mesh_vao = 0, mesh_buffers[4] = {0, 0, 0, 0};  // positions, normals, colours, indices
  GLuint red_vao = 0, red_buffers[2] = {0, 0};          // positions, normals
  GLuint line_vao = 0, line_buffer = 0;
  GLsizei mesh_indices = 0, red_vertices = 0;
  bool cull = false;
  std::vector<Batch> batches;
  std::vector<Vector3f> screen_points;  // pixels, converted per draw
  std::vector<std::pair<std::size_t, std::size_t>> screen_ranges;
  std::vector<Vector3f> line_points;
  Eigen::AlignedBox3d bounds;
  int width = 0, height = 0;
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.mesh_program = link({{GL_VERTEX_SHADER, kMeshVertex}, {GL_FRAGMENT_SHADER, kMeshFragment}});
  m.line_program = link({{GL_VERTEX_SHADER, kLineVertex},
                         {GL_GEOMETRY_SHADER, kLineGeometry},
                         {GL_FRAGMENT_SHADER, kLineFragment}});
  m.point_program = link({{GL_VERTEX_SHADER, kLineVertex}, {GL_FRAGMENT_SHADER, kPointFragment}});
  glGenVertexArrays(1, &m.mesh_vao);
  glGenBuffers(4, m.mesh_buffers);
  glGenVertexArrays(1, &m.red_vao);
  glGenBuffers(2, m.red_buffers);
  glGenVertexArrays(1, &m.line_vao);
  glGenBuffers(1, &m.line_buffer);
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  glDeleteBuffers(4, m.mesh_buffers);
  glDeleteBuffers(2, m.red_buffers);
  glDeleteVertexArrays(1, &m.red_vao);
  glDeleteBuffers(1, &m.line_buffer);
  glDeleteVertexArrays(1, &m.mesh_vao);
  glDeleteVertexArrays(1, &m.line_vao);
  glDeleteProgram(m.mesh_program);
  glDeleteProgram(m.line_program);
  glDeleteProgram(m.point_program);
}

void Renderer::upload(const Scene& scene) {
  Impl& m = *impl_;
  m.bounds = scene.bounds;
  m.cull = scene.cull_back_faces;
  auto attribute = [](GLuint buffer, GLuint location, const void* data, std::size_t bytes) {
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
    glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(location);
  };
  // Indexed: each vertex is shaded once, not once per face around it.
  glBindVertexArray(m.mesh_vao);
  attribute(m.mesh_buffers[0], 0, scene.positions.data(),
            scene.positions.size() * sizeof(Vector3f));
  attribute(m.mesh_buffers[1], 1, scene.normals.data(), scene.normals.size() * sizeof(Vector3f));
  attribute(m.mesh_buffers[2], 2, scene.colours.data(), scene.colours.size() * sizeof(Rgb));
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.mesh_buffers[3]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(scene.triangles.size() * sizeof(unsigned)),
               scene.triangles.data(), GL_STATIC_DRAW);
  m.mesh_indices = static_cast<GLsizei>(scene.triangles.size());
  // The red faces: their own corners, the colour a constant attribute.
  glBindVertexArray(m.red_vao);
  attribute(m.red_buffers[0], 0, scene.red_positions.data(),
            scene.red_positions.size() * sizeof(Vector3f));
  attribute(m.red_buffers[1], 1, scene.red_normals.data(),
            scene.red_normals.size() * sizeof(Vector3f));
  glDisableVertexAttribArray(2);
  m.red_vertices = static_cast<GLsizei>(scene.red_positions.size());
  glBindVertexArray(0);
  upload_overlays(scene);
}

void Renderer::upload_overlays(const Scene& scene) {
  Impl& m = *impl_;
  m.line_points.clear();
  m.batches.clear();
  m.screen_ranges.clear();
  m.screen_points.clear();
  for (const auto& line : scene.lines) {
    Batch b;
    b.first = static_cast<GLint>(m.line_points.size());
    b.colour = colour_of(line.layer);
    b.width = line.width_px;
    b.on_top = line.on_top;
    const std::size_t n = line.points.size();
    for (std::size_t i = 0; i + 1 < n + (line.closed && n > 2 ? 1 : 0); ++i) {
      m.line_points.push_back(line.points[i].cast<float>());
      m.line_points.push_back(line.points[(i + 1) % n].cast<float>());
    }
    b.count = static_cast<GLsizei>(m.line_points.size()) - b.first;
    if (b.count > 0) m.batches.push_back(b);
  }
  if (!scene.points.empty()) {
    Batch b;
    b.first = static_cast<GLint>(m.line_points.size());
    for (const auto& p : scene.points) m.line_points.push_back(p.cast<float>());
    b.count = static_cast<GLsizei>(scene.points.size());
    b.colour = scene.point_colour;
    b.width = -11;  // negative: points of that diameter
    b.on_top = true;
    m.batches.push_back(b);
  }
  for (const auto& s : scene.screen_lines) {
    const std::size_t first = m.screen_points.size();
    for (std::size_t i = 0; i + 1 < s.points.size(); ++i) {
      m.screen_points.emplace_back(s.points[i].cast<float>().x(), s.points[i].cast<float>().y(), 0);
      m.screen_points.emplace_back(s.points[i + 1].cast<float>().x(),
                                   s.points[i + 1].cast<float>().y(), 0);
    }
    m.screen_ranges.emplace_back(first, m.screen_points.size() - first);
    Batch b;
    b.colour = colour_of(s.layer);
    b.width = s.width_px;
    b.on_top = true;
    b.screen = true;
    m.batches.push_back(b);
  }
}

void Renderer::draw(const Camera& camera, const RenderOptions& options) {
  Impl& m = *impl_;
  const Matrix4f view = view_matrix(camera);
  const Matrix4f projection = projection_matrix(camera, m.bounds);
  const Matrix4f view_projection = projection * view;
  glViewport(0, 0, camera.width, camera.height);
  glClearColor(options.background[0], options.background[1], options.background[2], 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  if (m.cull && camera.near_clip == 0) {  // (clipped open, the inside shows)
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
  } else {
    glDisable(GL_CULL_FACE);
  }

  glUseProgram(m.mesh_program);
  glUniformMatrix4fv(glGetUniformLocation(m.mesh_program, "view"), 1, GL_FALSE, view.data());
  glUniformMatrix4fv(glGetUniformLocation(m.mesh_program, "projection"), 1, GL_FALSE,
                     projection.data());
  glUniform1i(glGetUniformLocation(m.mesh_program, "flat_colour"), 0);
  glBindVertexArray(m.mesh_vao);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1, 1);
  glDrawElements(GL_TRIANGLES, m.mesh_indices, GL_UNSIGNED_INT, nullptr);
  if (m.red_vertices > 0) {  // over the same faces at the same depth (GL_LEQUAL)
    glBindVertexArray(m.red_vao);
    glVertexAttrib3fv(2, colours::kIntersecting.data());
    glDrawArrays(GL_TRIANGLES, 0, m.red_vertices);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  if (options.wireframe) {
    glBindVertexArray(m.mesh_vao);
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    glUniform1i(glGetUniformLocation(m.mesh_program, "flat_colour"), 1);
    const float grey[3] = {0.35f, 0.35f, 0.38f};
    glUniform3fv(glGetUniformLocation(m.mesh_program, "line_colour"), 1, grey);
    glDrawElements(GL_TRIANGLES, m.mesh_indices, GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }

  glDisable(GL_CULL_FACE);  // the lines' quads face either way

  // Lines and points: the 3D ones, then the screen's, each batch with its own state.
  std::vector<Vector3f> all = m.line_points;
  const std::size_t screen_first = all.size();
  for (const auto& p : m.screen_points)  // pixels to clip space, in front of everything
    all.emplace_back(2 * p.x() / camera.width - 1, 1 - 2 * p.y() / camera.height, -1);
  glBindVertexArray(m.line_vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.line_buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(Vector3f)), all.data(),
               GL_DYNAMIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  const Matrix4f identity = Matrix4f::Identity();
  std::size_t screen_index = 0;
  for (auto b : m.batches) {
    if (b.screen) {
      b.first = static_cast<GLint>(screen_first + m.screen_ranges[screen_index].first);
      b.count = static_cast<GLsizei>(m.screen_ranges[screen_index].second);
      ++screen_index;
    }
    if (b.on_top) {
      glDisable(GL_DEPTH_TEST);
    } else {
      glEnable(GL_DEPTH_TEST);
    }
    const bool points = b.width < 0;
    const GLuint program = points ? m.point_program : m.line_program;
    glUseProgram(program);
    glUniformMatrix4fv(glGetUniformLocation(program, "view_projection"), 1, GL_FALSE,
                       b.screen ? identity.data() : view_projection.data());
    glUniform3fv(glGetUniformLocation(program, "line_colour"), 1, b.colour.data());
    if (points) {
      glPointSize(-b.width);
      glDrawArrays(GL_POINTS, b.first, b.count);
      continue;
    }
    glUniform2f(glGetUniformLocation(program, "viewport"), 0.5f * camera.width,
                0.5f * camera.height);
    glUniform1f(glGetUniformLocation(program, "width"), 0.5f * b.width);
    glUniform1f(glGetUniformLocation(program, "depth_pull"), b.on_top ? 0.0f : 0.002f);
    glDrawArrays(GL_LINES, b.first, b.count);
  }
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(0);
}

}  // namespace sketchbone::viewer
