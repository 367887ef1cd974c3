#include "session/codec.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/input_file.h"

namespace sketchbone::session {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------
// Parsing: the whole file is checked before anything runs, so that an unusable session
// file (exit 1) never leaves half a run behind. Every error names the JSON pointer
// (RFC 6901) of the value it is about.

struct ParseError {
  std::string code, message, pointer;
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
  const std::string pixels = "a whole number of pixels from 1 to " + std::to_string(kMaxImageSide);
  c.width =
      static_cast<int>(parse_integer(need("width"), at(where, "width"), 1, kMaxImageSide, pixels));
  c.height = static_cast<int>(
      parse_integer(need("height"), at(where, "height"), 1, kMaxImageSide, pixels));
  if (j.contains("ortho_height")) {
    c.ortho_height = parse_number(j["ortho_height"], at(where, "ortho_height"));
  } else if (j.contains("fov_y_deg")) {
    c.fov_y_deg = parse_number(j["fov_y_deg"], at(where, "fov_y_deg"));
  } else {
    fail(where, "the camera needs \"fov_y_deg\" (perspective) or \"ortho_height\" (orthographic)");
  }
  if (j.contains("near_clip")) c.near_clip = parse_number(j["near_clip"], at(where, "near_clip"));
  if (auto ok = validate_camera(c); !ok.ok()) fail(where, ok.error().message);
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

// A name among the choices of an option: what it names, or the parser's error (its own
// code, e.g. invalid_method) at the option's pointer.
template <class T>
T parse_choice(Result<T> choice, const std::string& where) {
  if (!choice.ok()) throw ParseError{choice.error().code, choice.error().message, where};
  return *choice;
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
      s.request.method = parse_choice(
          selection::parse_one_stroke_method(parse_name(value, key_at, "a name")), key_at);
    } else if (key == "end_planes") {
      s.request.end_planes = parse_choice(selection::parse_end_plane_method(parse_name(
                                              value, key_at, "\"regression\" or \"axis\"")),
                                          key_at);
    } else if (key == "anchors") {
      s.request.anchors =
          static_cast<int>(parse_integer(value, key_at, 3, 1024, "a whole number from 3 to 1024"));
    } else if (key == "bones") {
      s.request.bones =
          static_cast<int>(parse_integer(value, key_at, 1, 32, "a whole number from 1 to 32"));
    } else if (key == "root_band") {
      s.request.root_band = parse_number(value, key_at);
      if (!(s.request.root_band >= 0 && s.request.root_band <= 8))
        fail(key_at, "expected a number from 0 to 8 (root-cut radii)");
    } else if (key == "alpha") {
      s.request.alpha = parse_choice(selection::parse_alpha_mode(parse_name(
                                         value, key_at, "\"fixed\", \"alternate\" or \"grid\"")),
                                     key_at);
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

// Options of a resolution: {} for the defaults, or some of {"pose", "surface", "meet",
// "max_fit_loss_px", "max_passes"}.
ResolveOptions parse_resolve(const json& v, const std::string& where) {
  if (!v.is_object())
    fail(where, "expected {} or {\"pose\", \"surface\", \"max_fit_loss_px\", ...}");
  ResolveOptions o;
  for (const auto& [key, value] : v.items()) {
    const std::string key_at = at(where, key);
    if (key == "pose" || key == "surface" || key == "meet") {
      if (!value.is_boolean()) fail(key_at, "expected true or false");
      (key == "pose" ? o.pose : key == "surface" ? o.surface : o.meet) = value.get<bool>();
    } else if (key == "max_fit_loss_px") {
      o.max_fit_loss_px = parse_number(value, key_at);
      if (!(o.max_fit_loss_px >= 0 && o.max_fit_loss_px < 1e6))
        fail(key_at, "expected a number of pixels from 0 to 1e6");
    } else if (key == "max_passes") {
      o.max_passes = static_cast<int>(
          parse_integer(value, key_at, 0, deform::kMaxResolvePasses,
                        "a whole number from 0 to " + std::to_string(deform::kMaxResolvePasses)));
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
    const std::string ext = lower_extension(step.path);
    if (ext != ".obj" && ext != ".glb" && ext != ".gltf")
      fail(where,
           "save_selection writes an OBJ of the cuts and skeleton (and a PLY of the "
           "mesh beside it), or all of it as glTF: name it NAME.obj, NAME.glb or NAME.gltf");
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
      d.resolve.emplace(
          parse_resolve_switch(v["resolve_intersections"], at(where, "resolve_intersections")));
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
  if (kind == "key") {
    if (!v.is_object() || !v.contains("time")) fail(where, "a key step is {\"time\": SECONDS}");
    const double t = parse_number(v["time"], at(where, "time"));
    if (!(t >= 0 && t <= 1e9)) fail(at(where, "time"), "a key's time is 0 to 1e9 seconds");
    return KeyStep{t};
  }
  if (kind == "chain")
    return ChainStep{static_cast<int>(
        parse_integer(v, where, 0, std::numeric_limits<int>::max(), "a whole number >= 0"))};
  fail(where, "unknown step \"" + kind + "\"");
}

// The text as JSON, read with the session file's limits. @throws ParseError
json parse_json_text(const std::string& text) {
  DocumentBuilder builder;
  if (!json::sax_parse(text, &builder) || !builder.error.empty()) {
    throw ParseError{"malformed_session",
                     "the session file is not valid JSON at " +
                         (builder.pointer.empty() ? std::string("/") : builder.pointer) + ": " +
                         builder.error,
                     builder.pointer};
  }
  return std::move(builder.root);
}

SessionSpec parse_session_text(const std::string& text, const std::string& session_path) {
  const json j = parse_json_text(text);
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
    spec.steps.push_back(parse_step(kind, s.begin().value(), at(where, kind)));
  }
  return spec;
}

}  // namespace

Result<SessionSpec> read_session_text(const std::string& text, const std::string& session_path,
                                      ReadFailure* failure) {
  try {
    return parse_session_text(text, session_path);
  } catch (const ParseError& e) {
    if (failure) *failure = {make_error(e.code, e.message), e.pointer};
    return make_error(e.code, e.message);
  } catch (const std::exception& e) {
    // Nothing in reading a session may end the program: whatever else is thrown (a JSON
    // type error that a check above missed, memory) is a malformed session too.
    const Error error = make_error("malformed_session",
                                   std::string("the session file could not be read: ") + e.what());
    if (failure) *failure = {error, ""};
    return error;
  }
}

Result<Step> read_step_text(const std::string& text, ReadFailure* failure) {
  try {
    const json s = parse_json_text(text);
    if (!s.is_object() || s.size() != 1) fail("", "a step is an object with exactly one key");
    const std::string kind = s.begin().key();
    return parse_step(kind, s.begin().value(), at("", kind));
  } catch (const ParseError& e) {
    if (failure) *failure = {make_error(e.code, e.message), e.pointer};
    return make_error(e.code, e.message);
  } catch (const std::exception& e) {
    const Error error = make_error("malformed_session", std::string("the step could not be read: ") + e.what());
    if (failure) *failure = {error, ""};
    return error;
  }
}

Result<SessionSpec> read_session_file(const std::string& path, ReadFailure* failure) {
  auto text = read_input_file(path, {"unreadable_session", "session file", kMaxSessionFileBytes});
  if (!text.ok()) {
    if (failure) *failure = {text.error(), ""};
    return text.error();
  }
  return read_session_text(*text, path, failure);
}

// ---------------------------------------------------------------------------------------
// Writing

namespace {

json vec3_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json camera_json(const Camera& c) {
  json j = {{"eye", vec3_json(c.eye)},
            {"target", vec3_json(c.target)},
            {"up", vec3_json(c.up)},
            {"width", c.width},
            {"height", c.height}};
  if (c.orthographic()) {
    j["ortho_height"] = c.ortho_height;
  } else {
    j["fov_y_deg"] = c.fov_y_deg;
  }
  if (c.near_clip > 0) j["near_clip"] = c.near_clip;
  return j;
}

json stroke_json(const selection::ScreenStroke& s) {
  json a = json::array();
  for (const auto& p : s) a.push_back(json::array({p.x(), p.y()}));
  return a;
}

// The options that differ from the defaults ({} for none).
json resolve_json(const ResolveOptions& o) {
  const ResolveOptions d;
  json j = json::object();
  if (o.pose != d.pose) j["pose"] = o.pose;
  if (o.surface != d.surface) j["surface"] = o.surface;
  if (o.meet != d.meet) j["meet"] = o.meet;
  if (o.max_fit_loss_px != d.max_fit_loss_px) j["max_fit_loss_px"] = o.max_fit_loss_px;
  if (o.max_passes != d.max_passes) j["max_passes"] = o.max_passes;
  return j;
}

json resolve_switch_json(const std::optional<ResolveOptions>& o) {
  if (!o) return false;
  const json j = resolve_json(*o);
  return j.empty() ? json(true) : j;
}

json select_json(const SelectRequest& r) {
  json strokes = json::array();
  for (std::size_t i = 0; i < r.strokes.size(); ++i) {
    if (i < r.turning.size() && !r.turning[i].empty()) {
      json views = json::array();
      for (const auto& part : r.turning[i])
        views.push_back(
            {{"camera", camera_json(part.camera)}, {"stroke", stroke_json(part.pixels)}});
      strokes.push_back({{"views", views}});
    } else {
      strokes.push_back(stroke_json(r.strokes[i]));
    }
  }
  json j = {{"strokes", strokes}};
  if (r.method) j["method"] = selection::method_name(*r.method);
  if (r.end_planes) j["end_planes"] = selection::end_plane_method_name(*r.end_planes);
  if (r.anchors > 0) j["anchors"] = r.anchors;
  if (r.bones > 0) j["bones"] = r.bones;
  if (r.root_band != skeleton::BindOptions().root_band) j["root_band"] = r.root_band;
  if (r.alpha) j["alpha"] = selection::alpha_mode_name(*r.alpha);
  if (r.prune) j["prune"] = *r.prune;
  if (!r.weights.empty()) j["weights"] = r.weights;
  return j;
}

struct StepWriter {
  json operator()(const CameraStep& s) const { return camera_json(s.camera); }
  json operator()(const SelectStep& s) const { return select_json(s.request); }
  json operator()(const InterpretationStep& s) const { return s.k; }
  json operator()(const UndoStep&) const { return json::object(); }
  json operator()(const RedoStep&) const { return json::object(); }
  json operator()(const SaveMeshStep& s) const { return s.path; }
  json operator()(const SaveSelectionStep& s) const { return s.path; }
  json operator()(const DeformStep& s) const {
    json j = {{"target", stroke_json(s.target)}};
    if (s.skinning == Skinning::kLinear) j["skinning"] = "linear";
    if (s.resolve) j["resolve_intersections"] = resolve_switch_json(*s.resolve);
    return j;
  }
  json operator()(const ResolveStep& s) const { return resolve_json(s.options); }
  json operator()(const ExportGltfStep& s) const { return s.path; }
  json operator()(const RenderStep& s) const { return s.path; }
  json operator()(const KeyStep& s) const { return {{"time", s.time}}; }
  json operator()(const ChainStep& s) const { return s.k; }
};

struct StepKind {
  std::string operator()(const CameraStep&) const { return "camera"; }
  std::string operator()(const SelectStep&) const { return "select"; }
  std::string operator()(const InterpretationStep&) const { return "interpretation"; }
  std::string operator()(const UndoStep&) const { return "undo"; }
  std::string operator()(const RedoStep&) const { return "redo"; }
  std::string operator()(const SaveMeshStep&) const { return "save_mesh"; }
  std::string operator()(const SaveSelectionStep&) const { return "save_selection"; }
  std::string operator()(const DeformStep&) const { return "deform"; }
  std::string operator()(const ResolveStep&) const { return "resolve_intersections"; }
  std::string operator()(const ExportGltfStep&) const { return "export_gltf"; }
  std::string operator()(const RenderStep&) const { return "render"; }
  std::string operator()(const KeyStep&) const { return "key"; }
  std::string operator()(const ChainStep&) const { return "chain"; }
};

}  // namespace

std::string step_kind(const Step& step) { return std::visit(StepKind{}, step); }

bool writes_file(const Step& step) {
  return std::holds_alternative<SaveMeshStep>(step) ||
         std::holds_alternative<SaveSelectionStep>(step) ||
         std::holds_alternative<ExportGltfStep>(step) || std::holds_alternative<RenderStep>(step);
}

std::string write_session(const SessionSpec& spec) {
  json j;
  j["format"] = "sketchbone-session/1";
  if (spec.mesh.builtin.empty()) {
    j["mesh"] = spec.mesh.path;
  } else {
    j["mesh"] = {{"builtin", spec.mesh.builtin}, {"faces", spec.mesh.builtin_faces}};
  }
  if (spec.resolve_after_deform)
    j["resolve_after_deform"] = resolve_switch_json(spec.resolve_after_deform);
  j["camera"] = camera_json(spec.camera);
  json steps = json::array();
  for (const Step& step : spec.steps)
    steps.push_back({{step_kind(step), std::visit(StepWriter{}, step)}});
  j["steps"] = steps;
  return j.dump(1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace sketchbone::session
