#pragma once
// `sketchbone view`: the window (GLFW, OpenGL 3.3 core, Dear ImGui) around viewer::App.

#include <string>

namespace sketchbone::viewer {

struct ViewOptions {
  std::string mesh;           // a mesh file, or a session file (.json), or
  std::string builtin;        // a bundled shape (default: the creature)
  int faces = 20000;          // of the bundled shape
  std::string replay;         // a replay file of input events (then no person is needed)
  std::string out_dir = ".";  // where the session, mesh, glTF and screenshots go
  int width = 1024, height = 768;
  bool hidden = false;  // an invisible window (for replays under Xvfb)
};

/// Runs the window until it is closed or the replay's quit event. @return the exit status
int run_view(const ViewOptions& options);

/// The window's libraries and their versions ("GLFW 3.3.8 ..., Dear ImGui 1.86").
std::string window_library_versions();

}  // namespace sketchbone::viewer
