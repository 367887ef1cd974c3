#include "deform/session_file.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <variant>

#include "deform/selection_export.h"
#include "deform/session.h"
#include "selection/atomic_file.h"

namespace sketchbone::deform {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using selection::Camera;

// ---------------------------------------------------------------------------------------
// Parsing: the whole file is checked before anything runs, so that an unusable session
// file (exit 1) never leaves half a run behind.

struct ParseError {
  std::string code, message;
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
struct UnavailableStep {
  std::string kind;
};  // in the format, not yet in this version

using Step = std::variant<CameraStep, SelectStep, InterpretationStep, UndoStep, RedoStep,
                          SaveMeshStep, SaveSelectionStep, DeformStep, ResolveStep, ExportGltfStep,
                          RenderStep, UnavailableStep>;

struct SessionSpec {
  MeshSource mesh;
  std::optional<ResolveOptions> resolve_after_deform;
  Camera camera;
  std::vector<std::pair<std::string, Step>> steps;  // kind, step
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ParseError{"malformed_session", where + ": " + what};
}

Eigen::Vector3d parse_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) fail(where, "expected numbers");
    v[i] = j[i].get<double>();
  }
  return v;
}

double parse_number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "expected a number");
  return j.get<double>();
}

Camera parse_camera(const json& j, const std::string& where) {
  if (!j.is_object())
    fail(where, "a camera is an object {eye, target, up, fov_y_deg, width, height}");
  Camera c;
  for (const char* key : {"eye", "target", "up", "width", "height"})
    if (!j.contains(key)) fail(where, std::string("the camera needs \"") + key + "\"");
  c.eye = parse_vec3(j["eye"], where + ".eye");
  c.target = parse_vec3(j["target"], where + ".target");
  c.up = parse_vec3(j["up"], where + ".up");
  if (!j["width"].is_number_integer() || !j["height"].is_number_integer())
    fail(where, "width and height are whole numbers of pixels");
  c.width = j["width"].get<int>();
  c.height = j["height"].get<int>();
  if (j.contains("ortho_height")) {
    c.ortho_height = parse_number(j["ortho_height"], where + ".ortho_height");
  } else if (j.contains("fov_y_deg")) {
    c.fov_y_deg = parse_number(j["fov_y_deg"], where + ".fov_y_deg");
  } else {
    fail(where, "the camera needs \"fov_y_deg\" (perspective) or \"ortho_height\" (orthographic)");
  }
  if (j.contains("near_clip")) c.near_clip = parse_number(j["near_clip"], where + ".near_clip");
  if (auto ok = selection::validate_camera(c); !ok.ok()) fail(where, ok.error().message);
  return c;
}

selection::ScreenStroke parse_stroke(const json& j, const std::string& where) {
  if (!j.is_array()) fail(where, "a stroke is a list of pixel positions [[u, v], ...]");
  selection::ScreenStroke s;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& p = j[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      fail(where + "[" + std::to_string(i) + "]", "expected [u, v]");
    s.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return s;
}

std::string parse_out_path(const json& j, const std::string& where) {
  if (!j.is_string() || j.get<std::string>().empty()) fail(where, "expected a file name");
  return j.get<std::string>();
}

SelectStep parse_select(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("strokes"))
    fail(where, "a select step is {\"strokes\": [STROKE] or [STROKE, STROKE], ...}");
  SelectStep s;
  const json& strokes = j["strokes"];
  if (!strokes.is_array() || strokes.empty() || strokes.size() > 2)
    fail(where + ".strokes", "one or two strokes");
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    const std::string at = where + ".strokes[" + std::to_string(i) + "]";
    if (!strokes[i].is_object()) {
      s.request.strokes.push_back(parse_stroke(strokes[i], at));
      continue;
    }
    // {"views": [{"camera": CAMERA, "stroke": STROKE}, ...]}: drawn while the view turned.
    const json& views = strokes[i].contains("views") ? strokes[i]["views"] : json();
    if (!views.is_array() || views.empty())
      fail(at, "a stroke is [[u, v], ...] or {\"views\": [{\"camera\": .., \"stroke\": ..}, ...]}");
    s.request.strokes.emplace_back();
    s.request.turning.resize(strokes.size());
    for (std::size_t k = 0; k < views.size(); ++k) {
      const std::string vat = at + ".views[" + std::to_string(k) + "]";
      if (!views[k].is_object() || !views[k].contains("camera") || !views[k].contains("stroke"))
        fail(vat, "a part of a stroke is {\"camera\": CAMERA, \"stroke\": [[u, v], ...]}");
      s.request.turning[i].push_back({parse_camera(views[k]["camera"], vat + ".camera"),
                                      parse_stroke(views[k]["stroke"], vat + ".stroke")});
    }
  }
  for (const auto& [key, value] : j.items()) {
    if (key == "strokes") continue;
    if (key == "method") {
      if (!value.is_string()) fail(where + ".method", "expected a name");
      s.request.method = value.get<std::string>();
    } else if (key == "end_planes") {
      if (!value.is_string()) fail(where + ".end_planes", "expected \"regression\" or \"axis\"");
      s.request.end_planes = value.get<std::string>();
    } else if (key == "anchors") {
      if (!value.is_number_integer() || value.get<int>() < 3 || value.get<int>() > 1024)
        fail(where + ".anchors", "expected a whole number from 3 to 1024");
      s.request.anchors = value.get<int>();
    } else if (key == "bones") {
      if (!value.is_number_integer() || value.get<int>() < 1 || value.get<int>() > 32)
        fail(where + ".bones", "expected a whole number from 1 to 32");
      s.request.bones = value.get<int>();
    } else if (key == "alpha") {
      if (!value.is_string())
        fail(where + ".alpha", "expected \"fixed\", \"alternate\" or \"grid\"");
      s.request.alpha = value.get<std::string>();
    } else if (key == "prune") {
      if (!value.is_boolean()) fail(where + ".prune", "expected true or false");
      s.request.prune = value.get<bool>();
    } else if (key == "weights") {
      if (!value.is_object()) fail(where + ".weights", "expected {\"criterion\": weight, ...}");
      for (const auto& [name, w] : value.items()) {
        if (!w.is_number()) fail(where + ".weights." + name, "expected a number");
        s.request.weights[name] = w.get<double>();
      }
      if (auto ok = selection::validate_weights(s.request.weights); !ok.ok())
        fail(where + ".weights", ok.error().message);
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
    if (key == "pose" || key == "surface") {
      if (!value.is_boolean()) fail(where + "." + key, "expected true or false");
      (key == "pose" ? o.pose : o.surface) = value.get<bool>();
    } else if (key == "max_fit_loss_px") {
      o.max_fit_loss_px = parse_number(value, where + "." + key);
      if (!(o.max_fit_loss_px >= 0 && o.max_fit_loss_px < 1e6))
        fail(where + "." + key, "expected a number of pixels >= 0");
    } else if (key == "max_passes") {
      if (!value.is_number_integer() || value.get<int>() < 0 || value.get<int>() > 10000)
        fail(where + "." + key, "expected a whole number from 0 to 10000");
      o.max_passes = value.get<int>();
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

Step parse_step(const std::string& kind, const json& v, const std::string& where) {
  if (kind == "camera") return CameraStep{parse_camera(v, where)};
  if (kind == "select") return parse_select(v, where);
  if (kind == "interpretation") {
    if (!v.is_number_integer() || v.get<int>() < 0) fail(where, "expected a whole number >= 0");
    return InterpretationStep{v.get<int>()};
  }
  if (kind == "undo") return UndoStep{};
  if (kind == "redo") return RedoStep{};
  if (kind == "save_mesh") return SaveMeshStep{parse_out_path(v, where)};
  if (kind == "save_selection") return SaveSelectionStep{parse_out_path(v, where)};
  if (kind == "deform") {
    if (!v.is_object() || !v.contains("target"))
      fail(where, "a deform step is {\"target\": STROKE}");
    DeformStep d;
    d.target = parse_stroke(v["target"], where + ".target");
    if (v.contains("skinning")) {
      const json& m = v["skinning"];
      if (m == "linear") {
        d.skinning = Skinning::kLinear;
      } else if (m != "dual_quaternion") {
        fail(where + ".skinning", "expected \"dual_quaternion\" or \"linear\"");
      }
    }
    if (v.contains("resolve_intersections"))
      d.resolve =
          parse_resolve_switch(v["resolve_intersections"], where + ".resolve_intersections");
    return d;
  }
  if (kind == "resolve_intersections") return ResolveStep{parse_resolve(v, where)};
  if (kind == "export_gltf") return ExportGltfStep{parse_out_path(v, where)};
  if (kind == "render") {
    RenderStep r{parse_out_path(v, where)};
    if (!r.path.ends_with(".png")) fail(where, "a render step writes a .png file");
    return r;
  }
  fail(where, "unknown step \"" + kind + "\"");
}

SessionSpec parse_session(const std::string& session_path) {
  std::ifstream in(session_path, std::ios::binary);
  if (!in)
    throw ParseError{"unreadable_session", "cannot read the session file '" + session_path + "'"};
  std::stringstream buf;
  buf << in.rdbuf();
  json j;
  try {
    j = json::parse(buf.str());
  } catch (const json::parse_error& e) {
    throw ParseError{"malformed_session",
                     "the session file is not valid JSON: " + std::string(e.what())};
  }
  if (!j.is_object()) fail("session", "expected a JSON object");
  if (!j.contains("format") || j["format"] != "sketchbone-session/1")
    fail("format", "expected \"sketchbone-session/1\"");
  SessionSpec spec;
  if (!j.contains("mesh")) fail("mesh", "the session names no mesh");
  const json& m = j["mesh"];
  if (m.is_string()) {
    const fs::path p(m.get<std::string>());
    spec.mesh.path = p.is_absolute()
                         ? p.string()
                         : (fs::path(session_path).parent_path() / p).lexically_normal().string();
  } else if (m.is_object() && m.contains("builtin") && m["builtin"].is_string()) {
    spec.mesh.builtin = m["builtin"].get<std::string>();
    if (m.contains("faces")) {
      if (!m["faces"].is_number_integer()) fail("mesh.faces", "expected a whole number");
      spec.mesh.builtin_faces = m["faces"].get<int>();
    }
  } else {
    fail("mesh", "expected a path or {\"builtin\": NAME}");
  }
  if (j.contains("resolve_after_deform"))
    spec.resolve_after_deform =
        parse_resolve_switch(j["resolve_after_deform"], "resolve_after_deform");
  if (!j.contains("camera")) fail("camera", "the session has no camera");
  spec.camera = parse_camera(j["camera"], "camera");
  if (!j.contains("steps") || !j["steps"].is_array()) fail("steps", "expected a list of steps");
  for (std::size_t i = 0; i < j["steps"].size(); ++i) {
    const json& s = j["steps"][i];
    const std::string where = "steps[" + std::to_string(i) + "]";
    if (!s.is_object() || s.size() != 1) fail(where, "each step is an object with exactly one key");
    const std::string kind = s.begin().key();
    spec.steps.emplace_back(kind, parse_step(kind, s.begin().value(), where));
  }
  return spec;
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
          {"pose_blend", r.pose_blend},
          {"contacts", r.contacts},
          {"fit_loss_px", r.fit_loss_px},
          {"views", views},
          {"passes", r.passes},
          {"moved_vertices", r.moved_vertices},
          {"max_move", r.max_move},
          {"timings_ms", timings_json(r.timings_ms)}};
}

json error_json(const Error& e) { return {{"code", e.code}, {"message", e.message}}; }

// Output files stay inside the output folder and never replace the input mesh.
Result<std::string> output_path(const std::string& out_dir, const std::string& name,
                                const std::string& input_mesh) {
  const fs::path rel(name);
  if (rel.is_absolute() || rel.lexically_normal().string().starts_with(".."))
    return make_error("invalid_path",
                      "'" + name + "' must be a file name inside the output folder");
  const fs::path full = (fs::path(out_dir) / rel).lexically_normal();
  std::error_code ec;
  if (!input_mesh.empty() && fs::exists(input_mesh, ec) && fs::exists(full, ec) &&
      fs::equivalent(full, input_mesh, ec)) {
    return make_error(
        "would_overwrite_input",
        "'" + name + "' is the input mesh: inputs are never overwritten, choose another name");
  }
  if (!full.parent_path().empty()) fs::create_directories(full.parent_path(), ec);
  return full.string();
}

struct Runner {
  Session& session;
  const std::string& out_dir;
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
  Status run_one(const SaveMeshStep& s, json& report) {
    auto path = output_path(out_dir, s.path, session.mesh_path());
    if (!path.ok()) return path.error();
    if (auto ok = selection::save_mesh(session.current_mesh(), *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
  Status run_one(const SaveSelectionStep& s, json& report) {
    if (!session.state().selection)
      return make_error("no_selection", "there is no selection to save: select first");
    auto path = output_path(out_dir, s.path, session.mesh_path());
    if (!path.ok()) return path.error();
    auto ply = output_path(out_dir, selection_ply_path(s.path), session.mesh_path());
    if (!ply.ok()) return ply.error();
    if (auto ok = save_selection(session.mesh(), *session.state().selection, *path); !ok.ok())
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
    auto path = output_path(out_dir, s.path, session.mesh_path());
    if (!path.ok()) return path.error();
    if (auto ok = session.export_gltf(*path); !ok.ok()) return ok;
    report["file"] = s.path;
    report["keyframes"] = session.keyframes().size();
    return ok_status();
  }
  Status run_one(const RenderStep& s, json& report) {
    if (!hooks.render)
      return make_error("unsupported_step", "this program draws no pictures (no renderer)");
    auto path = output_path(out_dir, s.path, session.mesh_path());
    if (!path.ok()) return path.error();
    if (auto ok = hooks.render(session, *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
  Status run_one(const UnavailableStep& s, json&) {
    return make_error("unsupported_step",
                      "the \"" + s.kind + "\" step is not available in this version of sketchbone");
  }
};

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

RunOutcome run_session_file(const std::string& session_path, const std::string& out_dir,
                            const RunHooks& hooks) {
  json report;
  report["format"] = "sketchbone-report/1";
  report["ok"] = true;
  report["steps"] = json::array();
  RunOutcome outcome;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  auto finish = [&](int code) {
    outcome.exit_code = code;
    outcome.report_json = report.dump(2) + "\n";
    const auto written =
        write_text_atomically((fs::path(out_dir) / "report.json").string(), outcome.report_json);
    if (!written.ok() && code == 0) outcome.exit_code = 1;
    return outcome;
  };

  SessionSpec spec;
  try {
    spec = parse_session(session_path);
  } catch (const ParseError& e) {
    report["ok"] = false;
    report["error"] = {{"step", -1}, {"code", e.code}, {"message", e.message}};
    return finish(1);
  }
  auto opened = Session::open(spec.mesh);
  if (!opened.ok()) {
    report["ok"] = false;
    report["error"] = {
        {"step", -1}, {"code", opened.error().code}, {"message", opened.error().message}};
    return finish(2);
  }
  Session& session = **opened;
  report["mesh"] = {{"vertices", session.mesh().n_vertices()}, {"faces", session.mesh().n_faces()}};
  if (!session.load_report().warnings.empty())
    report["mesh"]["warnings"] = session.load_report().warnings;
  if (auto ok = session.set_camera(spec.camera); !ok.ok()) {
    report["ok"] = false;
    report["error"] = {{"step", -1}, {"code", ok.error().code}, {"message", ok.error().message}};
    return finish(2);
  }
  session.set_auto_resolve(spec.resolve_after_deform);
  Runner runner{session, out_dir, hooks};
  for (std::size_t i = 0; i < spec.steps.size(); ++i) {
    const auto& [kind, step] = spec.steps[i];
    json step_report;
    step_report["kind"] = kind;
    const auto t0 = std::chrono::steady_clock::now();
    const Status status = runner.run(step, step_report);
    step_report["time_ms"] = ms_since(t0);
    step_report["ok"] = status.ok();
    if (!status.ok()) step_report["error"] = error_json(status.error());
    report["steps"].push_back(step_report);
    if (!status.ok()) {
      report["ok"] = false;
      report["error"] = {
          {"step", i}, {"code", status.error().code}, {"message", status.error().message}};
      return finish(2);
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
      report["ok"] = false;
      report["error"] = {{"step", static_cast<int>(spec.steps.size())},
                         {"code", status.error().code},
                         {"message", status.error().message}};
      return finish(2);
    }
  }
  return finish(0);
}

}  // namespace sketchbone::deform
