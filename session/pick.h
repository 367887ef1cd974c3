#pragma once
// `sketchbone pick`: what lies under a pixel of a session's camera, on its mesh at rest,
// for turning a picture into strokes (README, "Your first session on your own mesh").

#include <Eigen/Core>
#include <string>

namespace sketchbone::session {

struct PickOutcome {
  int exit_code = 0;        // 0 the pixel hit the mesh; 1 it missed, or the session is unusable
  std::string report_json;  // sketchbone-pick/1 (README), what the command prints
};

/// Reads the session file (its mesh and camera; no step is run) and picks the pixel: the
/// surface point, its face and normal, the limb's cross-section there (its axis, centre and
/// radius) and the stroke across the limb that the camera shows of that cross-section.
PickOutcome pick_in_session(const std::string& session_path, const Eigen::Vector2d& pixel,
                            double step_px = 6);

}  // namespace sketchbone::session
