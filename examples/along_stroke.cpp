// along_stroke: the stroke a person would draw along a limb, for writing one-stroke
// session files. It projects a polyline inside the limb (the skeleton of an earlier
// report, or points given) through the session's camera, optionally carried on in 3D past
// either end, and prints its pixels as a session-file stroke. Seen through the camera, the
// pixels of an inner polyline land on the limb's visible side, as a drawn stroke does.
//
//   along_stroke SESSION.json (--report REPORT.json [--step-index K] | --points x y z ...)
//                [--before F] [--after F] [--spacing PX]

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "session/codec.h"

using Eigen::Vector2d;
using Eigen::Vector3d;
namespace sel = sketchbone::selection;

int main(int argc, char** argv) {
  CLI::App app{"along_stroke: print a limb's inner polyline as a stroke seen by the camera"};
  std::string session_path, report_path;
  std::vector<double> flat;
  int step_index = -1;
  double before = 0, after = 0, spacing = 5;
  app.add_option("session", session_path, "the session file whose camera sees the stroke")
      ->required();
  app.add_option("--report", report_path, "a report whose selection's skeleton is the polyline");
  app.add_option("--step-index", step_index,
                 "which step of the report holds the selection (default: the first that does)");
  app.add_option("--points", flat, "the polyline, x y z ...");
  app.add_option("--before", before, "carry the start on by this fraction of the length");
  app.add_option("--after", after, "carry the end on by this fraction of the length");
  app.add_option("--spacing", spacing, "pixels between printed points");
  CLI11_PARSE(app, argc, argv);

  using nlohmann::json;
  auto session = sketchbone::session::read_session_file(session_path);
  if (!session.ok()) return std::fprintf(stderr, "%s\n", session.error().message.c_str()), 1;
  const sketchbone::Camera cam = session->camera;

  std::vector<Vector3d> poly;
  if (!report_path.empty()) {
    std::ifstream report_in(report_path);
    const json report = json::parse(report_in, nullptr, false);
    if (report.is_discarded() || !report.is_object())
      return std::fprintf(stderr, "%s is not a report (JSON)\n", report_path.c_str()), 1;
    // The selection of step K, or without --step-index the first step that holds one; a
    // report whose select step failed has none, and says why.
    const json* steps = report.contains("steps") && report["steps"].is_array() ? &report["steps"] : nullptr;
    const json* selection = nullptr;
    for (int i = 0; steps && i < static_cast<int>(steps->size()); ++i) {
      const json& step = (*steps)[i];
      if ((step_index < 0 || i == step_index) && step.is_object() && step.contains("selection")) {
        selection = &step["selection"];
        break;
      }
    }
    if (!selection) {
      std::string why;
      if (report.contains("error") && report["error"].is_object())
        why = " (the run failed: " + report["error"].value("code", std::string("?")) + ": " +
              report["error"].value("message", std::string()) + ")";
      return std::fprintf(stderr, "the report holds no selection%s%s\n",
                          step_index >= 0 ? " at that step" : "", why.c_str()),
             1;
    }
    if (!selection->contains("skeleton") || !(*selection)["skeleton"].is_array())
      return std::fprintf(stderr, "the report's selection has no skeleton\n"), 1;
    for (const auto& p : (*selection)["skeleton"]) {
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
          !p[2].is_number())
        return std::fprintf(stderr, "the report's skeleton holds a point that is not [x, y, z]\n"), 1;
      poly.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    }
  }
  for (std::size_t i = 0; i + 2 < flat.size(); i += 3)
    poly.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
  if (poly.size() < 2) return std::fprintf(stderr, "need at least two points\n"), 1;
  double length = 0;
  for (std::size_t i = 1; i < poly.size(); ++i) length += (poly[i] - poly[i - 1]).norm();
  const Vector3d head = (poly[0] - poly[1]).normalized();
  const Vector3d tail = (poly.back() - poly[poly.size() - 2]).normalized();
  poly.insert(poly.begin(), poly.front() + before * length * head);
  poly.push_back(poly.back() + after * length * tail);

  // Pixels of the polyline, finely, then printed every `spacing` pixels.
  std::vector<Vector2d> fine;
  for (std::size_t i = 0; i + 1 < poly.size(); ++i)
    for (int k = 0; k < 200; ++k)
      if (auto p =
              sketchbone::project_to_pixel(cam, poly[i] + (k / 200.0) * (poly[i + 1] - poly[i])))
        fine.push_back(*p);
  if (auto p = sketchbone::project_to_pixel(cam, poly.back())) fine.push_back(*p);
  std::printf("[");
  double walked = spacing;
  bool first = true;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    if (i > 0) walked += (fine[i] - fine[i - 1]).norm();
    if (walked < spacing && i + 1 < fine.size()) continue;
    walked = 0;
    std::printf("%s[%.1f, %.1f]", first ? "" : ", ", fine[i].x(), fine[i].y());
    first = false;
  }
  std::printf("]\n");
}
