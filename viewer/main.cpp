// The sketchbone program. `run` replays a session file without a window
// (../shared/SESSION_FORMAT.md), its pictures drawn offscreen.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <vector>

#include "deform/session_file.h"
#include "viewer/offscreen.h"
#include "viewer/window.h"

int main(int argc, char** argv) {
  CLI::App app{
      "sketchbone: select a limb with strokes, get its 3D skeleton and region of interest"};
  app.require_subcommand(1);
  std::string session_path, out_dir;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "replay a session file without a window");
  run->add_option("session", session_path, "the session file (sketchbone-session/1)")->required();
  run->add_option("--out", out_dir, "folder for report.json and the files the steps write")
      ->required();
  run->add_flag("--quiet,-q", quiet, "print nothing; the report says everything");
  std::string render_png;
  run->add_option("--render", render_png,
                  "after the last step, draw the current view into this PNG (in the --out "
                  "folder), with no display");
  sketchbone::viewer::ViewOptions view_options;
  std::string view_input;
  std::vector<int> size;
  CLI::App* view = app.add_subcommand("view", "open the window: sketch, select, deform");
  view->add_option("mesh", view_input, "a mesh file (OBJ, OFF, PLY, STL); default the creature");
  view->add_option("--builtin", view_options.builtin, "a bundled shape instead of a file");
  view->add_option("--faces", view_options.faces, "faces of the bundled shape");
  view->add_option("--replay", view_options.replay, "drive the window with recorded input events");
  view->add_option("--out", view_options.out_dir,
                   "folder for the saved session, mesh, glTF and screenshots");
  view->add_option("--size", size, "window size in pixels (W H)")->expected(2);
  view->add_flag("--hidden", view_options.hidden, "an invisible window (replays)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  if (view->parsed()) {
    view_options.mesh = view_input;
    if (size.size() == 2) {
      view_options.width = size[0];
      view_options.height = size[1];
    }
    return sketchbone::viewer::run_view(view_options);
  }
  sketchbone::deform::RunHooks hooks;
  hooks.render = sketchbone::viewer::render_png;
  hooks.final_render = render_png;
  const auto outcome = sketchbone::deform::run_session_file(session_path, out_dir, hooks);
  if (!quiet) {
    if (outcome.exit_code == 0) {
      std::printf("sketchbone: ok, report in %s/report.json\n", out_dir.c_str());
    } else {
      std::fprintf(stderr, "sketchbone: failed (exit %d), see %s/report.json\n", outcome.exit_code,
                   out_dir.c_str());
    }
  }
  return outcome.exit_code;
}
