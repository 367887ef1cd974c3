#include "session/run.h"

#include <atomic>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <variant>

#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/output_folder.h"
#include "core/stage_clock.h"
#include "session/report.h"
#include "session/selection_export.h"

namespace sketchbone::session {

namespace {

using nlohmann::json;

// Runs the steps of a session on it, each adding its fields to its report. Without an
// output folder (the viewer's replay) the steps that write files are refused.
struct Runner {
  Session& session;
  const OutputFolder* out = nullptr;
  const RunHooks* hooks = nullptr;

  Status run(const Step& step, json& report) {
    if (!out && writes_file(step))
      return make_error("unsupported_step", "the " + step_kind(step) +
                                                " step writes a file: it "
                                                "runs in `sketchbone run`, into its output folder");
    return std::visit([&](const auto& s) { return run_one(s, report); }, step);
  }
  Status run_one(const CameraStep& s, json&) { return session.set_camera(s.camera); }
  // The current chain's selection, which chain it is and what it hangs from.
  json chain_selection_json() const {
    const SessionState& st = session.state();
    const Chain& c = *st.chain();
    json j = selection_json(*c.selection, c.joints);
    j["chain"] = st.current;
    j["parent"] = parent_json(c.parent);
    return j;
  }
  Status run_one(const SelectStep& s, json& report) {
    if (auto ok = session.select(s.request); !ok.ok()) return ok;
    report["selection"] = chain_selection_json();
    return ok_status();
  }
  Status run_one(const InterpretationStep& s, json& report) {
    if (auto ok = session.choose_interpretation(s.k); !ok.ok()) return ok;
    report["interpretation"] = s.k;
    report["selection"] = chain_selection_json();
    return ok_status();
  }
  Status run_one(const ChainStep& s, json& report) {
    if (auto ok = session.choose_chain(s.k); !ok.ok()) return ok;
    report["chain"] = s.k;
    return ok_status();
  }
  // The options with the resolution's work counted in `done`, which the progress line
  // reads while it runs.
  ResolveOptions counted(ResolveOptions options, std::atomic<int>& done) const {
    if (hooks && hooks->progress) {
      options.progress = &done;
      hooks->progress->count(&done, deform::most_progress(options));
    }
    return options;
  }
  Status run_one(const UndoStep&, json&) { return session.undo(); }
  Status run_one(const RedoStep&, json&) { return session.redo(); }
  // Where an output goes: resolved inside the folder, its folders made. Called after the
  // step's own checks, so that a refused step leaves no folder behind.
  Result<std::string> place(const std::string& name, const std::vector<std::string>& others = {}) {
    auto path = out->resolve(name, others);
    if (!path.ok()) return path;
    if (auto ok = out->make_folders_for(*path); !ok.ok()) return ok.error();
    return path;
  }
  Status run_one(const SaveMeshStep& s, json& report) {
    auto path = out->resolve(s.path);
    if (!path.ok()) return path.error();
    if (!mesh_format_of(s.path)) {
      return make_error("unsupported_format", "cannot write " + quoted_path(s.path) +
                                                  ": name it .obj, .off, .ply or .stl");
    }
    if (auto ok = out->make_folders_for(*path); !ok.ok()) return ok;
    if (auto ok = save_mesh(session.current_mesh(), *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
  Status run_one(const SaveSelectionStep& s, json& report) {
    if (!session.state().chain())
      return make_error("no_selection", "there is no selection to save: select first");
    const auto& selection = *session.state().chain()->selection;
    if (selection_is_gltf(s.path)) {  // one file
      auto path = place(s.path);
      if (!path.ok()) return path.error();
      if (auto ok = save_selection(session.mesh(), selection, *path); !ok.ok()) return ok;
      report["files"] = {s.path};
      return ok_status();
    }
    auto path = out->resolve(s.path);
    if (!path.ok()) return path.error();
    auto ply = place(selection_ply_path(s.path), {*path});
    if (!ply.ok()) return ply.error();
    if (auto ok = save_selection(session.mesh(), selection, *path, *ply); !ok.ok()) return ok;
    report["files"] = {s.path, selection_ply_path(s.path)};
    return ok_status();
  }
  Status run_one(const DeformStep& s, json& report) {
    // The session's own resolve options come back however the step ends (a throw included),
    // and the progress line forgets the counter before it goes.
    struct Restore {
      Session& session;
      std::optional<ResolveOptions> options;
      Progress* progress;
      ~Restore() {
        session.set_auto_resolve(options);
        if (progress) progress->count(nullptr, 0);
      }
    } restore{session, session.auto_resolve(), hooks ? hooks->progress : nullptr};
    if (s.resolve) session.set_auto_resolve(*s.resolve);
    std::atomic<int> done{0};
    if (session.auto_resolve()) session.set_auto_resolve(counted(*session.auto_resolve(), done));
    const Status status = session.deform(s.target, s.skinning);
    if (!status.ok()) return status;
    const json measured = deform_json(session, session.state());
    for (const auto& [key, value] : measured.items()) report[key] = value;
    return ok_status();
  }
  Status run_one(const ResolveStep& s, json& report) {
    std::atomic<int> done{0};
    struct Forget {  // the progress line forgets the counter before it goes
      Progress* progress;
      ~Forget() {
        if (progress) progress->count(nullptr, 0);
      }
    } forget{hooks ? hooks->progress : nullptr};
    if (auto ok = session.resolve_intersections(counted(s.options, done)); !ok.ok()) return ok;
    const SessionState& st = session.state();
    const json r = resolve_json(*st.resolve);
    for (const auto& [key, value] : r.items()) report[key] = value;
    report["chain"] = st.current;
    report["joints"] = to_json(session.chain_joints(st, st.current));
    // Added field: the whole mesh's faces in self-intersections the rest mesh lacks, as a
    // deform's report counts them (`before`, `after` and `resolved` are the chain's: pairs
    // new to the mesh as it was with this chain at rest).
    report["intersecting_faces"] = st.intersecting_faces ? st.intersecting_faces->size() : 0;
    return ok_status();
  }
  Status run_one(const ExportGltfStep& s, json& report) {
    if (!session.state().chain())
      return make_error("no_selection", "there is no rig to export: select first");
    auto path = place(s.path);
    if (!path.ok()) return path.error();
    if (auto ok = session.export_gltf(*path); !ok.ok()) return ok;
    report["file"] = s.path;
    report["keyframes"] = session.keyframes().size();
    return ok_status();
  }
  Status run_one(const KeyStep& s, json& report) {
    if (auto ok = session.key(s.time); !ok.ok()) return ok;
    report["time"] = s.time;
    report["keyframes"] = session.keyframes().size();
    return ok_status();
  }
  Status run_one(const RenderStep& s, json& report) {
    if (!hooks || !hooks->render)
      return make_error("unsupported_step", "this program draws no pictures (no renderer)");
    auto path = place(s.path);
    if (!path.ok()) return path.error();
    if (auto ok = hooks->render(session, *path); !ok.ok()) return ok;
    report["file"] = s.path;
    return ok_status();
  }
};

// The chains of the session's current state: their bones, parents and ROI sizes.
json chains_json(const Session& session) {
  json chains = json::array();
  for (const Chain& c : session.state().chains)
    chains.push_back({{"bones", c.rig->bones()},
                      {"parent", parent_json(c.parent)},
                      {"roi_vertices", c.selection->roi.vertices.size()}});
  return chains;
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
  const Session* opened_session = nullptr;
  auto finish = [&]() {
    if (opened_session) report["chains"] = chains_json(*opened_session);
    outcome.report_json = dump(report);
    const auto written = write_text_atomically(report_path, outcome.report_json);
    if (!written.ok()) {
      outcome.report_error = written.error().message;
      if (outcome.exit_code == 0) outcome.exit_code = 1;
    }
    return outcome;
  };

  ReadFailure failure;
  auto read = read_session_file(session_path, &failure);
  if (!read.ok()) {
    fail_with(failure.error, -1, 1, failure.pointer);
    return finish();
  }
  const SessionSpec& spec = *read;
  if (!spec.mesh.path.empty()) out.protect(spec.mesh.path);
  Result<std::unique_ptr<Session>> opened = make_error("out_of_memory", "");
  try {
    opened = hooks.open ? hooks.open(spec.mesh) : Session::open(spec.mesh, hooks.progress);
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
  opened_session = &session;
  report["mesh"] = {{"vertices", session.mesh().n_vertices()}, {"faces", session.mesh().n_faces()}};
  // Added: how long the mesh took to load (read, parse, build: "load") and to index.
  json load_times = json::object();
  double load_ms = 0;
  for (const auto& [stage, ms] : session.load_report().timings_ms) {
    load_times[stage] = ms;
    if (stage != "index") load_ms += ms;
  }
  load_times["load"] = load_ms;
  report["mesh"]["timings_ms"] = load_times;
  if (!session.load_report().warnings.empty())
    report["mesh"]["warnings"] = session.load_report().warnings;
  if (auto ok = session.set_camera(spec.camera); !ok.ok()) {
    fail_with(ok.error(), -1, 2);
    return finish();
  }
  session.set_auto_resolve(spec.resolve_after_deform);
  Runner runner{session, &out, &hooks};
  // run --render when a step failed: the state before it (a failed step changes nothing)
  // with the strokes the step was given, so that a person sees what did not work.
  auto render_failure = [&](std::size_t i, const Step& step) {
    if (hooks.final_render.empty() || !hooks.render_failed) return;
    std::vector<std::vector<Eigen::Vector2d>> strokes;
    if (const auto* select = std::get_if<SelectStep>(&step)) {
      for (const auto& s : select->request.strokes) strokes.push_back(s);
    } else if (const auto* deform = std::get_if<DeformStep>(&step)) {
      strokes.push_back(deform->target);
    }
    json render;
    render["file"] = hooks.final_render;
    render["failed_step"] = i;
    Status drawn = ok_status();
    auto path = out.resolve(hooks.final_render);
    if (!path.ok()) {
      drawn = path.error();
    } else {
      try {
        drawn = hooks.render_failed(session, *path, strokes);
      } catch (const std::exception& e) {
        drawn = make_error("internal_error", "drawing the failed step: " + printable(e.what()));
      }
    }
    render["ok"] = drawn.ok();
    if (!drawn.ok()) render["error"] = error_json(drawn.error());
    report["render"] = render;
  };
  struct Finished {  // however the run ends from here on
    const RunHooks& hooks;
    const Session& session;
    ~Finished() {
      if (hooks.finished) hooks.finished(session);
    }
  } finished{hooks, session};
  for (std::size_t i = 0; i < spec.steps.size(); ++i) {
    const Step& step = spec.steps[i];
    if (hooks.interrupted && hooks.interrupted()) {  // stopped between steps, the report whole
      fail_with(make_error("interrupted", "the run was interrupted before step " +
                                              std::to_string(i) + "; the steps before it ran"),
                static_cast<int>(i), 2);
      return finish();
    }
    json step_report;
    step_report["kind"] = step_kind(step);
    if (hooks.progress)
      hooks.progress->stage("step " + std::to_string(i + 1) + " of " + std::to_string(spec.steps.size()) +
                            ": " + step_kind(step));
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
      render_failure(i, step);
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

Status apply_step(Session& session, const Step& step) {
  json report;
  Runner runner{session};
  try {
    return runner.run(step, report);
  } catch (const std::bad_alloc&) {
    return make_error("out_of_memory", "the step needed more memory than there is");
  }
}

}  // namespace sketchbone::session
