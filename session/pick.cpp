#include "session/pick.h"

#include <nlohmann/json.hpp>

#include "selection/limb_section.h"
#include "session/codec.h"
#include "session/report.h"
#include "session/session.h"

namespace sketchbone::session {

namespace {

// One key a line, each value on its line whole: short enough to read, easy to parse.
std::string text_of(const nlohmann::json& out) {
  std::string text = "{";
  const char* sep = "\n";
  for (const auto& [key, value] : out.items()) {
    text += sep + std::string("  ") + nlohmann::json(key).dump() + ": " + value.dump();
    sep = ",\n";
  }
  return text + "\n}\n";
}

PickOutcome failed(const Error& error, nlohmann::json out) {
  out["error"] = error_json(error);
  return {1, text_of(out)};
}

}  // namespace

PickOutcome pick_in_session(const std::string& session_path, const Eigen::Vector2d& pixel,
                            double step_px) {
  nlohmann::json out;
  out["format"] = "sketchbone-pick/1";
  out["pixel"] = {pixel.x(), pixel.y()};
  if (!pixel.allFinite())
    return failed(Error{"invalid_pixel", "the pixel's coordinates are not finite numbers"}, out);
  auto spec = read_session_file(session_path);
  if (!spec.ok()) return failed(spec.error(), out);
  auto session = Session::open(spec->mesh);
  if (!session.ok()) return failed(session.error(), out);
  const MeshIndex& index = (*session)->index();
  auto pick = selection::pick_pixel(index, spec->camera, pixel, {}, step_px);
  if (!pick.ok()) {
    out["hit"] = false;
    return failed(pick.error(), out);
  }
  out["hit"] = true;
  out["point"] = to_json(pick->surface.point);
  out["face"] = pick->surface.face.idx();
  out["normal"] = to_json(pick->surface.normal);
  out["distance"] = pick->distance;
  if (pick->section) {
    const auto& s = *pick->section;
    out["section"] = {{"axis", to_json(s.plane.normal)},
                      {"centre", to_json(s.cut.centre)},
                      {"circumference", s.cut.circumference},
                      {"radius", s.radius},
                      {"obliqueness", s.obliqueness}};
    nlohmann::json stroke = nlohmann::json::array();
    for (const auto& q : pick->stroke) stroke.push_back({q.x(), q.y()});
    out["stroke"] = std::move(stroke);
  } else {
    out["section"] = nullptr;
    out["section_error"] = pick->section_error;
  }
  return {0, text_of(out)};
}

}  // namespace sketchbone::session
