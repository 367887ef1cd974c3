#pragma once
// What the renderer draws, built from a session's state without touching OpenGL: the mesh
// as it is now (smooth normals, a colour per vertex: the region of interest tinted, faces
// of new self-intersections red), and overlays as the seed's figures draw them — strokes
// red, cuts green, skeleton blue — plus strokes still being drawn, in pixels.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "session/session.h"

namespace sketchbone::viewer {

using Rgb = std::array<float, 3>;

/// What an overlay line is: its colour follows (strokes red, cuts green, skeleton blue, a
/// stroke being drawn orange), and the app replaces its own layer without touching the rest.
enum class Layer { kStroke, kCut, kSkeleton, kDrawing };

Rgb colour_of(Layer layer);

struct Polyline {
  Layer layer = Layer::kStroke;
  std::vector<Eigen::Vector3d> points;
  float width_px = 2;
  bool closed = false;
  bool on_top = false;  // drawn over the mesh (the skeleton lies inside it)
};

struct ScreenLine {  // in pixels of the camera the scene is drawn with
  Layer layer = Layer::kStroke;
  std::vector<Eigen::Vector2d> points;
  float width_px = 3;
};

struct Scene {
  std::vector<Eigen::Vector3f> positions, normals;  // per vertex
  std::vector<Rgb> colours;                         // per vertex
  std::vector<unsigned> triangles;                  // three vertex indices per face
  // The faces of new self-intersections, drawn red over the mesh: corner by corner.
  std::vector<Eigen::Vector3f> red_positions, red_normals;
  std::vector<Polyline> lines;          // drawn over the mesh, depth-tested
  std::vector<Eigen::Vector3d> points;  // joints
  Rgb point_colour{0.1f, 0.2f, 0.9f};
  std::vector<ScreenLine> screen_lines;  // on top of everything
  Eigen::AlignedBox3d bounds;
  int intersecting_faces = 0;
  // A closed mesh whose faces turn outward shows no back face: the renderer skips them
  // (on software OpenGL that is most of a frame's time). Open meshes show their inside.
  bool cull_back_faces = false;
};

namespace colours {
inline constexpr Rgb kMesh{0.78f, 0.78f, 0.80f};
inline constexpr Rgb kRoi{0.98f, 0.70f, 0.40f};
inline constexpr Rgb kIntersecting{0.90f, 0.08f, 0.08f};
inline constexpr Rgb kStroke{0.90f, 0.10f, 0.10f};
inline constexpr Rgb kDrawing{0.95f, 0.35f, 0.10f};  // a stroke being drawn
inline constexpr Rgb kCut{0.10f, 0.75f, 0.20f};
inline constexpr Rgb kSkeleton{0.10f, 0.25f, 0.95f};
inline constexpr Rgb kBackground{1.0f, 1.0f, 1.0f};
}  // namespace colours

struct SceneOptions {
  bool roi = true, cuts = true, skeleton = true, strokes = true, intersections = true;
};

/// The session's current state as a scene.
Scene build_scene(const session::Session& session, const SceneOptions& options = {});

}  // namespace sketchbone::viewer
