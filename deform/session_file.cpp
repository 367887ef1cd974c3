#include "deform/session_file.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <variant>

#include "deform/selection_export.h"
#include "deform/session.h"
#include "selection/atomic_file.h"
#include "selection/input_file.h"
#include "selection/output_folder.h"

namespace sketchbone::deform {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using selection::Camera;

// ---------------------------------------------------------------------------------------
// Parsing: the whole file is checked before anything runs, so that an unusable session
// file (exit 1) never leaves half a run behind. Every error names the JSON pointer
// (RFC 6901) of the value it is about.

struct ParseError {
  std::string code, message, pointer;
};

struct CameraStep {
  Camera camera;
};
struct SelectStep {
  SelectRequest request;
};
struct InterpretationStep {
  int k = 0;
};
struct UndoStep {};
struct RedoStep {};
struct SaveMeshStep {
  std::string path;
};
struct SaveSelectionStep {
  std::string path;
};
struct ExportGltfStep {
  std::string path;
};
struct DeformStep {
  selection::ScreenStroke target;
  Skinning skinning = Skinning::kDualQuaternion;
  std::optional<ResolveOptions> resolve;  // resolve its intersections at once
};
struct ResolveStep {
  ResolveOptions options;
};
struct RenderStep {
  std::string path;
};
struct UnavailableStep {  // in the format, not yet in this version
  std::string kind;
};

using Step = std::variant<CameraStep, SelectStep, InterpretationStep, UndoStep, RedoStep,
                          SaveMeshStep, SaveSelectionStep, DeformStep, ResolveStep, ExportGltfStep,
                          RenderStep, UnavailableStep>;

struct SessionSpec {
  MeshSource mesh;
  std::optional<ResolveOptions> resolve_after_deform;
  Camera camera;
  std::vector<std::pair<std::string, Step>> steps;  // kind, step
};

// A session file nests a camera's vector at depth 9; nothing legitimate goes deeper.
constexpr std::size_t kMaxDepth = 64;

std::string pointer_segment(std::string key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Builds the document from nlohmann's SAX events, so that the place of any failure of
// the text itself (bad syntax, bytes that are not UTF-8, a number beyond double range,
// nesting too deep) is known as a JSON pointer, and no exception leaves the parser.
class DocumentBuilder {
 public:
  json root;
  std::string error;    // why it stopped, when it did
  std::string pointer;  // where

  bool null() { return put(json(nullptr)); }
  bool boolean(bool v) { return put(json(v)); }
  bool number_integer(json::number_integer_t v) { return put(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return put(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return put(json(v)); }
  bool string(json::string_t& v) { return put(json(std::move(v))); }
  bool binary(json::binary_t&) { return put(json()); }  // not in JSON text
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    levels_.back().key = std::move(k);
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const json::exception& e) {
    return stop(e.what());
  }

 private:
  struct Level {
    json* value;
    std::string key;  // objects: the key of the member being read
  };

  // The pointer of the value being read now.
  std::string where() const {
    std::string p;
    for (std::size_t i = 0; i < levels_.size(); ++i) {
      const Level& l = levels_[i];
      const bool last = i + 1 == levels_.size();
      p += '/';
      if (l.value->is_array()) {
        const std::size_t n = l.value->size();
        p += std::to_string(last ? n : n - 1);
      } else {
        p += pointer_segment(l.key);
      }
    }
    return p;
  }
  bool stop(const std::string& why) {
    error = why;
    pointer = where();
    return false;
  }
  json* place(json&& v) {
    if (levels_.empty()) {
      root = std::move(v);
      return &root;
    }
    json& parent = *levels_.back().value;
    if (parent.is_array()) {
      parent.push_back(std::move(v));
      return &parent.back();
    }
    json& slot = parent[levels_.back().key];
    slot = std::move(v);
    return &slot;
  }
  bool put(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json&& v) {
    if (levels_.size() >= kMaxDepth)
      return stop("values nest deeper than " + std::to_string(kMaxDepth) + " levels");
    // A container's elements live in the container (an object's in a std::map, whose
    // nodes stay put), and only the innermost open container grows.
    levels_.push_back({place(std::move(v)), {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return true;
  }

  std::vector<Level> levels_;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ParseError{"malformed_session",
                   "at " + (where.empty() ? std::string("/") : where) + ": " + what, where};
}

std::string at(const std::string& where, const std::string& key) {
  return where + "/" + pointer_segment(key);
}
std::string at(const std::string& where, std::size_t index) {
  return where + "/" + std::to_string(index);
}

const json& member(const json& j, const std::string& where, const char* key,
                   const std::string& what) {
  if (!j.contains(key)) fail(where, what);
  return j[key];
}

// A finite number. The parser refuses numbers beyond double range; a finite but absurd
// value is refused where its meaning is known (the camera, the stroke).
double parse_number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "expected a number");
  return j.get<double>();
}

// A whole number from lo to hi: values past the range are refused, never wrapped.
long long parse_integer(const json& j, const std::string& where, long long lo, long long hi,
                        const std::string& what) {
  if (j.is_number_float()) {  // 2000.0 and 1e3 are whole numbers too
    const double d = j.get<double>();
    if (d != std::floor(d) || !(d >= static_cast<double>(lo) && d <= static_cast<double>(hi)))
      fail(where, "expected " + what);
    return static_cast<long long>(d);
  }
  if (!j.is_number_integer()) fail(where, "expected " + what);
  if (j.is_number_unsigned()) {  // every integer without a sign
    const auto u = j.get<json::number_unsigned_t>();
    if (u > static_cast<json::number_unsigned_t>(hi) || static_cast<long long>(u) < lo)
      fail(where, "expected " + what);
    return static_cast<long long>(u);
  }
  const auto v = j.get<json::number_integer_t>();
  if (v < lo || v > hi) fail(where, "expected " + what);
  return v;
}

Eigen::Vector3d parse_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z]");
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) v[i] = parse_number(j[i], at(where, i));
  return v;
}

Camera parse_camera(const json& j, const std::string& where) {
  if (!j.is_object())
    fail(where, "a camera is an object {eye, target, up, fov_y_deg, width, height}");
  Camera c;
  auto need = [&](const char* key) -> const json& {
    return member(j, where, key, std::string("the camera needs \"") + key + "\"");
  };
  c.eye = parse_vec3(need("eye"), at(where, "eye"));
  c.target = parse_vec3(need("target"), at(where, "target"));
  c.up = parse_vec3(need("up"), at(where, "up"));
  const std::string pixels =
      "a whole number of pixels from 1 to " + std::to_string(selection::kMaxImageSide);
  c.width = static_cast<int>(
      parse_integer(need("width"), at(where, "width"), 1, selection::kMaxImageSide, pixels));
  c.height = static_cast<int>(
      parse_integer(need("height"), at(where, "height"), 1, selection::kMaxImageSide, pixels));
  if (j.contains("ortho_height")) {
    c.ortho_height = parse_number(j["ortho_height"], at(where, "ortho_height"));
  } else if (j.contains("fov_y_deg")) {
    c.fov_y_deg = parse_number(j["fov_y_deg"], at(where, "fov_y_deg"));
  } else {
    fail(where, "the camera needs \"fov_y_deg\" (perspective) or \"ortho_height\" (orthographic)");
  }
  if (j.contains("near_clip")) c.near_clip = parse_number(j["near_clip"], at(where, "near_clip"));
  if (auto ok = selection::validate_camera(c); !ok.ok()) fail(where, ok.error().message);
  return c;
}

selection::ScreenStroke parse_stroke(const json& j, const std::string& where) {
  if (!j.is_array()) fail(where, "a stroke is a list of pixel positions [[u, v], ...]");
  selection::ScreenStroke s;
  s.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& p = j[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      fail(at(where, i), "expected [u, v]");
    s.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return s;
}

std::string parse_out_path(const json& j, const std::string& where) {
  if (!j.is_string() || j.get<std::string>().empty()) fail(where, "expected a file name");
  const std::string name = j.get<std::string>();
  if (name.find('\0') != std::string::npos) fail(where, "a file name has no NUL character");
  return name;
}

std::string parse_name(const json& j, const std::string& where, const std::string& what) {
  if (!j.is_string()) fail(where, "expected " + what);
  return j.get<std::string>();
}

SelectStep parse_select(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("strokes"))
    fail(where, "a select step is {\"strokes\": [STROKE] or [STROKE, STROKE], ...}");
  SelectStep s;
  const json& strokes = j["strokes"];
  const std::string strokes_at = at(where, "strokes");
  if (!strokes.is_array() || strokes.empty() || strokes.size() > 2)
    fail(strokes_at, "one or two strokes");
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    const std::string stroke_at = at(strokes_at, i);
    if (!strokes[i].is_object()) {
      s.request.strokes.push_back(parse_stroke(strokes[i], stroke_at));
      continue;
    }
    // {"views": [{"camera": CAMERA, "stroke": STROKE}, ...]}: drawn while the view turned.
    const json& views = strokes[i].contains("views") ? strokes[i]["views"] : json();
    if (!views.is_array() || views.empty())
      fail(stroke_at,
           "a stroke is [[u, v], ...] or {\"views\": [{\"camera\": .., \"stroke\": ..}, ...]}");
    s.request.strokes.emplace_back();
    s.request.turning.resize(strokes.size());
    for (std::size_t k = 0; k < views.size(); ++k) {
      const std::string view_at = at(at(stroke_at, "views"), k);
      if (!views[k].is_object() || !views[k].contains("camera") || !views[k].contains("stroke"))
        fail(view_at, "a part of a stroke is {\"camera\": CAMERA, \"stroke\": [[u, v], ...]}");
      s.request.turning[i].push_back({parse_camera(views[k]["camera"], at(view_at, "camera")),
                                      parse_stroke(views[k]["stroke"], at(view_at, "stroke"))});
    }
  }
  for (const auto& [key, value] : j.items()) {
    const std::string key_at = at(where, key);
    if (key == "strokes") continue;
    if (key == "method") {
      s.request.method = parse_name(value, key_at, "a name");
    } else if (key == "end_planes") {
      s.request.end_planes = parse_name(value, key_at, "\"regression\" or \"axis\"");
    } else if (key == "anchors") {
      s.request.anchors =
          static_cast<int>(parse_integer(value, key_at, 3, 1024, "a whole number from 3 to 1024"));
    } else if (key == "bones") {
      s.request.bones =
          static_cast<int>(parse_integer(value, key_at, 1, 32, "a whole number from 1 to 32"));
    } else if (key == "alpha") {
      s.request.alpha = parse_name(value, key_at, "\"fixed\", \"alternate\" or \"grid\"");
    } else if (key == "prune") {
      if (!value.is_boolean()) fail(key_at, "expected true or false");
      s.request.prune = value.get<bool>();
    } else if (key == "weights") {
      if (!value.is_object()) fail(key_at, "expected {\"criterion\": weight, ...}");
      for (const auto& [name, w] : value.items())
        s.request.weights[name] = parse_number(w, at(key_at, name));
      if (auto ok = selection::validate_weights(s.request.weights); !ok.ok())
        fail(key_at, ok.error().message);
    }
    // Other keys are options of later versions; they are ignored, as the format allows.
  }
  return s;
}

// Options of a resolution: {} for the defaults, or some of {"pose", "surface",
// "max_fit_loss_px", "max_passes"}.
ResolveOptions parse_resolve(const json& v, const std::string& where) {
  if (!v.is_object())
    fail(where, "expected {} or {\"pose\", \"surface\", \"max_fit_loss_px\", ...}");
  ResolveOptions o;
  for (const auto& [key, value] : v.items()) {
    const std::string key_at = at(where, key);
    if (key == "pose" || key == "surface") {
      if (!value.is_boolean()) fail(key_at, "expected true or false");
      (key == "pose" ? o.pose : o.surface) = value.get<bool>();
    } else if (key == "max_fit_loss_px") {
      o.max_fit_loss_px = parse_number(value, key_at);
      if (!(o.max_fit_loss_px >= 0 && o.max_fit_loss_px < 1e6))
        fail(key_at, "expected a number of pixels from 0 to 1e6");
    } else if (key == "max_passes") {
      o.max_passes = static_cast<int>(
          parse_integer(value, key_at, 0, kMaxResolvePasses,
                        "a whole number from 0 to " + std::to_string(kMaxResolvePasses)));
    }
    // Other keys are options of later versions; they are ignored, as the format allows.
  }
  return o;
}

// true, false or the options of a resolution.
std::optional<ResolveOptions> parse_resolve_switch(const json& v, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>() ? std::optional(ResolveOptions{}) : std::nullopt;
  return parse_resolve(v, where);
}

// The extension of a file name, lower case.
std::string lower_extension(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

Step parse_step(const std::string& kind, const json& v, const std::string& where) {
  if (kind == "camera") return CameraStep{parse_camera(v, where)};
  if (kind == "select") return parse_select(v, where);
  if (kind == "interpretation")
    return InterpretationStep{static_cast<int>(
        parse_integer(v, where, 0, std::numeric_limits<int>::max(), "a whole number >= 0"))};
  if (kind == "undo") return UndoStep{};
  if (kind == "redo") return RedoStep{};
  if (kind == "save_mesh") return SaveMeshStep{parse_out_path(v, where)};
  if (kind == "save_selection") {
    SaveSelectionStep step{parse_out_path(v, where)};
    if (lower_extension(step.path) != ".obj")
      fail(where,
           "save_selection writes an OBJ of the cuts and skeleton (and a PLY of the "
           "mesh beside it): name it NAME.obj");
    return step;
  }
  if (kind == "deform") {
    if (!v.is_object() || !v.contains("target"))
      fail(where, "a deform step is {\"target\": STROKE}");
    DeformStep d;
    d.target = parse_stroke(v["target"], at(where, "target"));
    if (v.contains("skinning")) {
      const json& m = v["skinning"];
      if (m == "linear") {
        d.skinning = Skinning::kLinear;
      } else if (m != "dual_quaternion") {
        fail(at(where, "skinning"), "expected \"dual_quaternion\" or \"linear\"");
      }
    }
    if (v.contains("resolve_intersections"))
      d.resolve =
          parse_resolve_switch(v["resolve_intersections"], at(where, "resolve_intersections"));
    return d;
  }
  if (kind == "resolve_intersections") return ResolveStep{parse_resolve(v, where)};
  if (kind == "export_gltf") {
    ExportGltfStep step{parse_out_path(v, where)};
    const std::string ext = lower_extension(step.path);
    if (ext != ".glb" && ext != ".gltf") fail(where, "export_gltf writes NAME.glb or NAME.gltf");
    return step;
  }
  if (kind == "render") {
    RenderStep r{parse_out_path(v, where)};
    if (lower_extension(r.path) != ".png") fail(where, "a render step writes a .png file");
    return r;
  }
  if (kind == "chain" || kind == "key") return UnavailableStep{kind};
  fail(where, "unknown step \"" + kind + "\"");
}

SessionSpec parse_session_text(const std::string& text, const std::string& session_path) {
  DocumentBuilder builder;
  if (!json::sax_parse(text, &builder) || !builder.error.empty()) {
    throw ParseError{"malformed_session",
                     "the session file is not valid JSON at " +
                         (builder.pointer.empty() ? std::string("/") : builder.pointer) + ": " +
                         builder.error,
                     builder.pointer};
  }
  const json& j = builder.root;
  if (!j.is_object()) fail("", "a session file is a JSON object");
  if (!j.contains("format") || j["format"] != "sketchbone-session/1")
    fail("/format", "expected \"sketchbone-session/1\"");
  SessionSpec spec;
  const json& m = member(j, "", "mesh", "the session names no mesh");
  if (m.is_string()) {
    const fs::path p(m.get<std::string>());
    if (m.get<std::string>().find('\0') != std::string::npos)
      fail("/mesh", "a path has no NUL character");
    spec.mesh.path = p.is_absolute()
                         ? p.string()
                         : (fs::path(session_path).parent_path() / p).lexically_normal().string();
  } else if (m.is_object() && m.contains("builtin") && m["builtin"].is_string()) {
    spec.mesh.builtin = m["builtin"].get<std::string>();
    if (m.contains("faces"))
      spec.mesh.builtin_faces = static_cast<int>(
          parse_integer(m["faces"], "/mesh/faces", kMinBuiltinFaces, kMaxBuiltinFaces,
                        "a whole number of faces from " + std::to_string(kMinBuiltinFaces) +
                            " to " + std::to_string(kMaxBuiltinFaces)));
  } else {
    fail("/mesh", "expected a path or {\"builtin\": NAME}");
  }
  if (j.contains("resolve_after_deform"))
    spec.resolve_after_deform =
        parse_resolve_switch(j["resolve_after_deform"], "/resolve_after_deform");
  spec.camera = parse_camera(member(j, "", "camera", "the session has no camera"), "/camera");
  const json& steps = member(j, "", "steps", "the session has no \"steps\"");
  if (!steps.is_array()) fail("/steps", "expected a list of steps");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const json& s = steps[i];
    const std::string where = at("/steps", i);
    if (!s.is_object() || s.size() != 1) fail(where, "each step is an object with exactly one key");
    const std::string kind = s.begin().key();
    spec.steps.emplace_back(kind, parse_step(kind, s.begin().value(), at(where, kind)));
  }
  return spec;
}

SessionSpec parse_session(const std::string& session_path) {
  auto text =
      read_input_file(session_path, {"unreadable_session", "session file", kMaxSessionFileBytes});
  if (!text.ok()) throw ParseError{text.error().code, text.error().message, ""};
  try {
    return parse_session_text(*text, session_path);
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    // Nothing in reading a session may end the program: whatever else is thrown (a JSON
    // type error that a check above missed, memory) is a malformed session too.
    throw ParseError{"malformed_session",
                     std::string("the session file could not be read: ") + e.what(), ""};
  }
}

// ---------------------------------------------------------------------------------------
// Report

json to_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json to_json(const std::vector<Eigen::Vector3d>& pts) {
  json a = json::array();
  for (const auto& p : pts) a.push_back(to_json(p));
  return a;
}

json timings_json(const std::vector<std::pair<std::string, double>>& timings) {
  // "total" is the sum of the stages unless a stage of that name measured it whole.
  json t = json::object();
  double total = 0;
  for (const auto& [stage, ms] : timings) {
    t[stage] = ms;
    if (stage != "total") total += ms;
  }
  if (!t.contains("total")) t["total"] = total;
  return t;
}

json selection_json(const selection::Selection& sel, const skeleton::Joints& joints) {
  json j;
  j["mode"] = sel.mode;
  j["method"] = sel.method;
  if (!sel.end_planes.empty()) j["end_planes"] = sel.end_planes;
  json strokes = json::array();
  for (const auto& s : sel.surface_strokes) strokes.push_back(to_json(s));
  j["surface_strokes"] = strokes;
  if (sel.geodesic)
    j["geodesic"] = {{"points", to_json(sel.geodesic->points)}, {"length", sel.geodesic->length}};
  json planes = json::array(), cuts = json::array();
  for (std::size_t i = 0; i < sel.planes.size(); ++i) {
    planes.push_back(
        {{"point", to_json(sel.planes[i].point)}, {"normal", to_json(sel.planes[i].normal)}});
    const auto& c = sel.cuts[i];
    cuts.push_back({{"centroid", to_json(c.centroid)},
                    {"centre", to_json(c.centre)},
                    {"circumference", c.circumference},
                    {"area", c.area},
                    {"form_factor", c.form_factor},
                    {"closed", c.closed},
                    {"polygon", to_json(c.polygon)}});
  }
  j["planes"] = planes;
  j["cuts"] = cuts;
  j["skeleton"] = to_json(sel.skeleton);
  j["joints"] = to_json(joints.positions);
  j["root"] = sel.root_at_first ? "first" : "last";
  j["roi_vertices"] = sel.roi.vertices;
  j["interpretations"] = sel.interpretations;
  j["interpretation"] = sel.interpretation;
  j["cost"] = sel.cost;
  j["cost_by_criterion"] = sel.cost_by_criterion;
  j["warnings"] = sel.warnings;
  j["timings_ms"] = timings_json(sel.timings_ms);
  return j;
}

json contact_json(const ContactMeasure& m) {
  return {{"intersecting_face_pairs", m.intersecting_face_pairs},
          {"penetrating_vertices", m.penetrating_vertices},
          {"max_depth", m.max_depth},
          {"folds", m.folds}};
}

json resolve_json(const ResolveReport& r) {
  json views = json::array();
  for (std::size_t v = 0; v < r.fit_after.size(); ++v) {
    views.push_back({{"rms_px_before", r.fit_before[v].rms_px},
                     {"rms_px", r.fit_after[v].rms_px},
                     {"max_px", r.fit_after[v].max_px}});
  }
  return {{"before", contact_json(r.before)},
          {"after", contact_json(r.after)},
          {"resolved", r.resolved},
          {"kept_input", r.kept_input},
          {"pose_blend", r.pose_blend},
          {"contacts", r.contacts},
          {"fit_loss_px", r.fit_loss_px},
          {"views", views},
          {"passes", r.passes},
          {"moved_vertices", r.moved_vertices},
          {"max_move", r.max_move},
          {"timings_ms", timings_json(r.timings_ms)}};
}

// Messages quote what they were given (paths, a parser's view of the bytes): written
// printable, so that bytes that are not UTF-8 stay readable in the report.
json error_json(const Error& e) { return {{"code", e.code}, {"message", printable(e.message)}}; }

struct Runner {
  Session& session;
  const OutputFolder& out;
  const RunHooks& hooks;

  Status run(const Step& step, json& report) {
    return std::visit([&](const auto& s) { return run_one(s, report); }, step);
  }
  Status run_one(const CameraStep& s, json&) { return session.set_camera(s.camera); }
  Status run_one(const SelectStep& s, json& report) {
    if (auto ok = session.select(s.request); !ok.ok()) return ok;
    report["selection"] = selection_json(*session.state().selection, *session.state().joints);
    return ok_status();
  }
  Status run_one(const InterpretationStep& s, json& report) {
    if (auto ok = session.choose_interpretation(s.k); !ok.ok()) return ok;
    report["interpretation"] = s.k;
    report["selection"] = selection_json(*session.state().selection, *session.state().joints);
    return ok_status();
  }
  Status run_one(const UndoStep&, json&) { return session.undo(); }
  Status run_one(const RedoStep&, json&) { return session.redo(); }
  // Where an output goes: resolved inside the folder, its folders made. Called after the
  // step's own checks, so that a refused step leaves no folder behind.
  Result<std::string> place(const std::string& name, const std::vector<std::string>& others = {}) {
    auto path = out.resolve(name, others);
    if (!path.ok()) return path;
    if (auto ok = out.make_folders_for(*path); !ok.ok()) return ok.error();
    return path;
  }
  Status run_one(const SaveMeshStep& s, json& report) {
    auto path = out.resolve(s.path);
    if (!path.ok()) return path.error();
    if (!selection::mesh_format_of(s.path)) {
      return make_error("unsupported_format", "cannot write " + quoted_path(s.path) +
                                                  ": name it .obj, .off, .ply or .stl");
    }
    if (auto ok = out.make_folders_for(*path); !ok.ok()) return ok;
    if (auto ok = selection::save_mesh(session.current_mesh(), *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
  Status run_one(const SaveSelectionStep& s, json& report) {
    if (!session.state().selection)
      return make_error("no_selection", "there is no selection to save: select first");
    auto path = out.resolve(s.path);
    if (!path.ok()) return path.error();
    auto ply = place(selection_ply_path(s.path), {*path});
    if (!ply.ok()) return ply.error();
    if (auto ok = save_selection(session.mesh(), *session.state().selection, *path, *ply); !ok.ok())
      return ok;
    report["files"] = {s.path, selection_ply_path(s.path)};
    return ok_status();
  }
  Status run_one(const DeformStep& s, json& report) {
    const auto session_default = session.auto_resolve();
    if (s.resolve) session.set_auto_resolve(s.resolve);
    const Status status = session.deform(s.target, s.skinning);
    session.set_auto_resolve(session_default);
    if (!status.ok()) return status;
    const SessionState& st = session.state();
    const FitReport& fit = st.deform->fit;
    report["fit"] = {{"rms_px", fit.rms_px},
                     {"max_px", fit.max_px},
                     {"iterations", fit.iterations},
                     {"converged", fit.converged}};
    report["joints"] = to_json(posed_joints(*st.rig, st.pose));
    report["bone_length_change"] = fit.bone_length_change;
    json views = json::array();
    for (const auto& v : fit.views) views.push_back({{"rms_px", v.rms_px}, {"max_px", v.max_px}});
    report["views"] = views;
    report["timings_ms"] = timings_json(st.deform->timings_ms);
    report["skinning"] = st.skinning == Skinning::kLinear ? "linear" : "dual_quaternion";
    if (st.resolve) report["intersections"] = resolve_json(*st.resolve);
    return ok_status();
  }
  Status run_one(const ResolveStep& s, json& report) {
    if (auto ok = session.resolve_intersections(s.options); !ok.ok()) return ok;
    const SessionState& st = session.state();
    const json r = resolve_json(*st.resolve);
    for (const auto& [key, value] : r.items()) report[key] = value;
    report["joints"] = to_json(posed_joints(*st.rig, st.pose));
    return ok_status();
  }
  Status run_one(const ExportGltfStep& s, json& report) {
    if (!session.state().rig)
      return make_error("no_selection", "there is no rig to export: select first");
    auto path = place(s.path);
    if (!path.ok()) return path.error();
    if (auto ok = session.export_gltf(*path); !ok.ok()) return ok;
    report["file"] = s.path;
    report["keyframes"] = session.keyframes().size();
    return ok_status();
  }
  Status run_one(const UnavailableStep& s, json&) {
    return make_error("unsupported_step", "the \"" + s.kind +
                                              "\" step (SESSION_FORMAT.md, Chains) is not in "
                                              "this version of sketchbone yet");
  }
  Status run_one(const RenderStep& s, json& report) {
    if (!hooks.render)
      return make_error("unsupported_step", "this program draws no pictures (no renderer)");
    auto path = place(s.path);
    if (!path.ok()) return path.error();
    if (auto ok = hooks.render(session, *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
};

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

std::string dump(const json& report) {
  // Every string in a report is UTF-8 already (paths pass through printable()); should
  // one not be, it is replaced rather than lose the whole report.
  return report.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace

RunOutcome run_session_file(const std::string& session_path, const std::string& out_dir,
                            const RunHooks& hooks) {
  json report;
  report["format"] = "sketchbone-report/1";
  report["ok"] = true;
  report["steps"] = json::array();
  RunOutcome outcome;
  auto fail_with = [&](const Error& e, int step, int code, const std::string& pointer = {}) {
    report["ok"] = false;
    report["error"] = error_json(e);
    report["error"]["step"] = step;
    if (!pointer.empty() || e.code == "malformed_session") report["error"]["pointer"] = pointer;
    outcome.error = e;
    outcome.error_step = step;
    outcome.exit_code = code;
  };

  auto folder = OutputFolder::open(out_dir);
  if (!folder.ok()) {  // nowhere to write the report
    fail_with(folder.error(), -1, 1);
    outcome.report_json = dump(report);
    outcome.report_error = folder.error().message;
    return outcome;
  }
  OutputFolder& out = *folder;
  out.protect(session_path);
  const std::string report_path = (out.root() / "report.json").string();
  if (out.is_protected(report_path)) {
    const Error e = make_error(
        "would_overwrite_input",
        "the session file " + quoted_path(session_path) +
            " is the report this run would write: inputs are never overwritten, give --out "
            "another folder");
    fail_with(e, -1, 1);
    outcome.report_json = dump(report);
    outcome.report_error = e.message;
    return outcome;
  }
  out.reserve("report.json");
  auto finish = [&]() {
    outcome.report_json = dump(report);
    const auto written = write_text_atomically(report_path, outcome.report_json);
    if (!written.ok()) {
      outcome.report_error = written.error().message;
      if (outcome.exit_code == 0) outcome.exit_code = 1;
    }
    return outcome;
  };

  SessionSpec spec;
  try {
    spec = parse_session(session_path);
  } catch (const ParseError& e) {
    fail_with(make_error(e.code, e.message), -1, 1, e.pointer);
    return finish();
  }
  if (!spec.mesh.path.empty()) out.protect(spec.mesh.path);
  Result<std::unique_ptr<Session>> opened = make_error("out_of_memory", "");
  try {
    opened = hooks.open ? hooks.open(spec.mesh) : Session::open(spec.mesh);
  } catch (const std::bad_alloc&) {
    opened = make_error("out_of_memory",
                        "the mesh needs more memory than there is: load a smaller mesh (or "
                        "fewer faces of a bundled shape)");
  } catch (const std::exception& e) {
    opened = make_error("internal_error", "opening the mesh failed: " + printable(e.what()));
  }
  if (!opened.ok()) {
    fail_with(opened.error(), -1, 2);
    return finish();
  }
  Session& session = **opened;
  report["mesh"] = {{"vertices", session.mesh().n_vertices()}, {"faces", session.mesh().n_faces()}};
  if (!session.load_report().warnings.empty())
    report["mesh"]["warnings"] = session.load_report().warnings;
  if (auto ok = session.set_camera(spec.camera); !ok.ok()) {
    fail_with(ok.error(), -1, 2);
    return finish();
  }
  session.set_auto_resolve(spec.resolve_after_deform);
  Runner runner{session, out, hooks};
  for (std::size_t i = 0; i < spec.steps.size(); ++i) {
    const auto& [kind, step] = spec.steps[i];
    if (hooks.interrupted && hooks.interrupted()) {  // stopped between steps, the report whole
      fail_with(make_error("interrupted", "the run was interrupted before step " +
                                              std::to_string(i) + "; the steps before it ran"),
                static_cast<int>(i), 2);
      return finish();
    }
    json step_report;
    step_report["kind"] = kind;
    const auto t0 = std::chrono::steady_clock::now();
    Status status = ok_status();
    try {
      status = runner.run(step, step_report);
    } catch (const std::bad_alloc&) {
      status = make_error("out_of_memory",
                          "the step needed more memory than there is: try a smaller mesh or "
                          "fewer anchors");
    } catch (const std::exception& e) {
      // Nothing a step does may end the run without its report.
      status = make_error("internal_error", "the step failed: " + printable(e.what()));
    }
    step_report["time_ms"] = ms_since(t0);
    step_report["ok"] = status.ok();
    if (!status.ok()) step_report["error"] = error_json(status.error());
    report["steps"].push_back(step_report);
    if (!status.ok()) {
      fail_with(status.error(), static_cast<int>(i), 2);
      return finish();
    }
  }
  if (!hooks.final_render.empty()) {  // run --render: the last state's picture
    json render;
    render["file"] = hooks.final_render;
    const Status status = runner.run_one(RenderStep{hooks.final_render}, render);
    render["ok"] = status.ok();
    if (!status.ok()) render["error"] = error_json(status.error());
    report["render"] = render;
    if (!status.ok()) {
      fail_with(status.error(), static_cast<int>(spec.steps.size()), 2);
      return finish();
    }
  }
  return finish();
}

}  // namespace sketchbone::deform
