#pragma once
// The demo's selection (examples/creature_front_leg.json): its camera on the bundled
// creature and the two strokes across the front leg, below the body and above the foot.

#include <vector>

#include "core/camera.h"
#include "selection/surface_stroke.h"

namespace sketchbone::testing {

inline Camera demo_camera() {
  Camera c;
  c.eye = {2.0, 1.3, 4.2};
  c.target = {0.3, 0.9, 0.0};
  c.up = {0, 1, 0};
  c.fov_y_deg = 40;
  c.width = 1024;
  c.height = 768;
  return c;
}

inline std::vector<selection::ScreenStroke> demo_strokes() {
  return {{{531.7, 469.3},
           {542.9, 472.5},
           {552.4, 473.3},
           {565.4, 473.3},
           {574.7, 472.5},
           {582.9, 470.0}},
          {{533.7, 554.8},
           {540.4, 560.8},
           {551.5, 562.5},
           {564.3, 562.5},
           {574.8, 561.0},
           {581.4, 557.0}}};
}

}  // namespace sketchbone::testing
