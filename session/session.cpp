#include "session/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/numeric.h"
#include "core/stage_clock.h"
#include "deform/gltf_export.h"
#include "deform/intersections.h"

namespace sketchbone::session {

Result<std::unique_ptr<Session>> Session::open(const MeshSource& source) {
  if (!source.builtin.empty()) {
    if (source.builtin_faces < kMinBuiltinFaces || source.builtin_faces > kMaxBuiltinFaces)
      return make_error("invalid_mesh_source", "a bundled shape takes " +
                                                   std::to_string(kMinBuiltinFaces) + " to " +
                                                   std::to_string(kMaxBuiltinFaces) + " faces");
    auto shape = make_builtin(source.builtin, {source.builtin_faces});
    if (!shape.ok()) return shape.error();
    return open(std::move(shape->mesh), source);
  }
  auto loaded = load_mesh(source.path);
  if (!loaded.ok()) return loaded.error();
  return open(std::move(loaded->mesh), source, std::move(loaded->report));
}

Result<std::unique_ptr<Session>> Session::open(Mesh mesh, const MeshSource& source,
                                               LoadReport report) {
  std::unique_ptr<Session> s(new Session());
  s->source_ = source;
  s->load_report_ = std::move(report);
  s->mesh_ = std::make_unique<Mesh>(std::move(mesh));
  auto index = index_mesh(*s->mesh_);
  if (!index.ok()) return index.error();
  s->index_ = std::make_unique<MeshIndex>(std::move(index).value());
  s->rest_.resize(s->mesh_->n_vertices());
  for (auto v : s->mesh_->vertices()) s->rest_[v.idx()] = position(*s->mesh_, v);
  return s;
}

Status Session::set_camera(const Camera& camera) {
  if (auto ok = validate_camera_for(camera, index_->centre, index_->diagonal); !ok.ok()) return ok;
  camera_ = camera;
  return ok_status();
}

void Session::push(SessionState state) {
  history_.resize(cursor_ + 1);  // a new action drops what could have been redone
  history_.push_back(std::move(state));
  cursor_ = history_.size() - 1;
}

Status Session::select(const SelectRequest& request) {
  if (auto ok = validate_camera(camera_); !ok.ok()) return ok;
  auto turning = [&](std::size_t i) {
    return i < request.turning.size() && !request.turning[i].empty();
  };
  if (request.strokes.size() == 1) {
    if (turning(0)) {
      return make_error("invalid_step",
                        "a stroke drawn while the view turned marks an end cut of a two-stroke "
                        "selection; one-stroke selection takes a stroke seen through one camera");
    }
    selection::OneStrokeOptions options;
    if (request.end_planes) {
      return make_error("invalid_step",
                        "end_planes applies to two strokes; one stroke takes \"method\"");
    }
    if (request.method) options.method = *request.method;
    if (request.alpha) options.joint = *request.alpha;
    if (request.prune) options.prune = *request.prune;
    options.anchors = request.anchors;
    for (const auto& [name, w] : request.weights) options.weights[name] = w;
    return push_selection(
        selection::select_one_stroke(*index_, camera_, request.strokes[0], options), 0,
        request.bones);
  }
  if (request.strokes.size() != 2)
    return make_error("invalid_step", "a selection takes one or two strokes");
  selection::TwoStrokeOptions options;
  if (request.end_planes) options.end_planes.method = *request.end_planes;
  if (request.alpha || request.prune) {
    return make_error("invalid_step",
                      "alpha and prune apply to one stroke; two strokes fix alpha at 90°");
  }
  if (request.method && *request.method != selection::OneStrokeMethod::kDp) {
    return make_error("invalid_step",
                      "two-stroke selection orients its inner planes by \"dp\" "
                      "(dynamic programming); method \"" +
                          selection::method_name(*request.method) + "\" applies to one stroke");
  }
  options.anchors = request.anchors;
  for (const auto& [name, w] : request.weights) options.weights[name] = w;
  auto views = [&](std::size_t i) {
    return turning(i) ? request.turning[i]
                      : std::vector<selection::StrokeView>{{camera_, request.strokes[i]}};
  };
  return push_selection(selection::select_two_strokes(*index_, views(0), views(1), options), 0,
                        request.bones);
}

Status Session::push_selection(Result<selection::Selection> sel, int interpretation, int bones) {
  if (!sel.ok()) return sel.error();
  SessionState state;
  state.interpretation = interpretation;
  state.bones_requested = bones;
  skeleton::JointOptions joint_options;
  joint_options.bones = bones;
  state.joints = skeleton::place_joints(*sel, joint_options);
  auto rig = skeleton::bind(*mesh_, *sel, *state.joints);
  if (!rig.ok()) return rig.error();
  state.rig = std::make_shared<const skeleton::Rig>(std::move(rig).value());
  state.pose = Pose::rest(*state.rig);
  state.selection = std::make_shared<const selection::Selection>(std::move(sel).value());
  push(std::move(state));
  return ok_status();
}

Status Session::deform(const selection::ScreenStroke& target, Skinning skinning,
                       double same_view_deg) {
  const auto t0 = std::chrono::steady_clock::now();
  const SessionState& cur = state();
  if (!cur.selection || !cur.rig)
    return make_error("no_selection", "there is no selection to deform: select first");
  if (auto ok = validate_camera(camera_); !ok.ok()) return ok;
  if (auto ok = selection::validate_stroke(camera_, target); !ok.ok()) return ok;
  SessionState next = cur;
  next.resolve.reset();  // a resolution belongs to the state it resolved, not to this one
  next.key_time.reset();  // and a key to the state it marked
  // A target from nearly the same view replaces the earlier one.
  const Eigen::Vector3d forward = camera_frame(camera_).forward;
  std::erase_if(next.targets, [&](const Target& t) {
    const double c = std::clamp(camera_frame(t.camera).forward.dot(forward), -1.0, 1.0);
    return std::acos(c) / kDeg < same_view_deg;
  });
  next.targets.push_back({camera_, target});
  auto fit = deform::fit_pose(*next.rig, next.targets, next.pose);
  if (!fit.ok()) return fit.error();
  const double fit_ms = ms_since(t0);
  auto positions = std::make_shared<std::vector<Eigen::Vector3d>>();
  deform::SkinOptions skin_options;
  skin_options.method = skinning;
  deform::skin(*next.rig, next.pose, rest_, *positions, skin_options);
  next.skinning = skinning;
  const double skin_ms = ms_since(t0) - fit_ms;
  next.positions = std::move(positions);
  double resolve_ms = 0;
  if (auto_resolve_) {
    resolve_state(next, *auto_resolve_);
    resolve_ms = next.resolve->timings_ms.back().second;
  }
  const double before_intersections_ms = ms_since(t0);
  find_intersections(next);
  const double total_ms = ms_since(t0);
  next.deform = DeformReport{*fit, {{"fit", fit_ms}, {"skin", skin_ms}}};
  if (auto_resolve_) next.deform->timings_ms.emplace_back("resolve", resolve_ms);
  next.deform->timings_ms.emplace_back("intersections", total_ms - before_intersections_ms);
  next.deform->timings_ms.emplace_back("total", total_ms);
  push(std::move(next));
  return ok_status();
}

const deform::Resolver& Session::resolver_for(const SessionState& state) {
  if (resolver_rig_ != state.rig) {
    resolver_ =
        std::make_unique<deform::Resolver>(index_->device, *mesh_, *state.selection, *state.rig);
    resolver_rig_ = state.rig;
  }
  return *resolver_;
}

void Session::find_intersections(SessionState& state) {
  state.intersecting_faces.reset();
  if (!state.positions || !state.rig) return;
  const auto& positions = *state.positions;
  // Where only the rig's vertices moved, the resolver's test of the rig's faces against the
  // rest (its BVH built once) is the whole answer; where a resolution's surface stage moved
  // others too (in this state or one it came from), the faces with a moved corner are tested.
  std::vector<char> in_rig(positions.size(), 0);
  for (int v : state.rig->vertices) in_rig[v] = 1;
  bool rig_only = true;
  for (std::size_t v = 0; v < positions.size() && rig_only; ++v)
    rig_only = in_rig[v] || positions[v] == rest_[v];
  std::vector<std::pair<int, int>> pairs;
  if (rig_only) {
    pairs = resolver_for(state).new_face_pairs(positions);
  } else {
    std::vector<int> faces;
    for (auto f : mesh_->faces())
      for (auto v : mesh_->fv_range(f))
        if (positions[v.idx()] != rest_[v.idx()]) {
          faces.push_back(f.idx());
          break;
        }
    pairs = deform::SelfIntersections(index_->device, *mesh_, faces).new_pairs(positions);
  }
  std::vector<int> faces;
  for (const auto& [f, g] : pairs) faces.insert(faces.end(), {f, g});
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  state.intersecting_faces = std::make_shared<const std::vector<int>>(std::move(faces));
}

void Session::resolve_state(SessionState& state, const ResolveOptions& options) {
  const deform::Resolver& resolver = resolver_for(state);
  auto positions = state.positions ? *state.positions : rest_;
  ResolveOptions o = options;
  o.skin.method = state.skinning;
  state.resolve = resolver.resolve(state.targets, state.pose, positions, o);
  state.positions = std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(positions));
}

Status Session::resolve_intersections(const ResolveOptions& options) {
  const SessionState& cur = state();
  if (!cur.selection || !cur.rig)
    return make_error("no_selection", "there is nothing deformed to resolve: select first");
  SessionState next = cur;
  next.key_time.reset();  // a key marks the state it was given, not this one
  resolve_state(next, options);
  find_intersections(next);
  push(std::move(next));
  return ok_status();
}

std::vector<Keyframe> Session::keyframes() const {
  const SessionState& cur = state();
  std::vector<Keyframe> keys;
  if (!cur.rig) return keys;
  std::size_t first = cursor_;
  while (first > 0 && history_[first - 1].rig == cur.rig) --first;
  bool keyed = false;
  for (std::size_t i = first; i <= cursor_; ++i) keyed |= history_[i].key_time.has_value();
  auto keyframe = [&](const SessionState& s, double time) {
    Keyframe key{s.pose, {}, time};
    if (s.resolve && s.resolve->moved_vertices > 0 && s.positions) {
      // What the surface stage moved: the state's positions less its pose's skinning.
      std::vector<Eigen::Vector3d> skinned = rest_;
      deform::SkinOptions o;
      o.method = s.skinning;
      deform::skin(*s.rig, s.pose, rest_, skinned, o);
      key.surface_moves.resize(rest_.size(), Eigen::Vector3d::Zero());
      for (std::size_t v = 0; v < rest_.size(); ++v)
        if ((*s.positions)[v] != skinned[v]) key.surface_moves[v] = (*s.positions)[v] - skinned[v];
    }
    return key;
  };
  if (keyed) {
    for (std::size_t i = first; i <= cursor_; ++i)
      if (history_[i].key_time) keys.push_back(keyframe(history_[i], *history_[i].key_time));
    return keys;
  }
  keys.push_back({Pose::rest(*cur.rig), {}, 0});
  for (std::size_t i = first; i <= cursor_; ++i)
    if (history_[i].deform) keys.push_back(keyframe(history_[i], static_cast<double>(keys.size())));
  return keys;
}

std::optional<double> Session::last_key_time() const {
  const SessionState& cur = state();
  for (std::size_t i = cursor_ + 1; i-- > 0 && history_[i].rig == cur.rig;)
    if (history_[i].key_time) return history_[i].key_time;
  return std::nullopt;
}

Status Session::key(double time_s) {
  const SessionState& cur = state();
  if (!cur.rig) return make_error("no_selection", "there is no pose to key: select first");
  if (!std::isfinite(time_s) || time_s < 0)
    return make_error("invalid_key_time", "a key's time is a number of seconds, 0 or more");
  if (const auto last = last_key_time(); last && !(time_s > *last))
    return make_error("invalid_key_time", "a key's time must come after the last key's (" +
                                              std::to_string(*last) + " s)");
  SessionState next = cur;
  next.key_time = time_s;
  push(std::move(next));
  return ok_status();
}

Status Session::export_gltf(const std::string& path) const {
  const SessionState& cur = state();
  if (!cur.rig) return make_error("no_selection", "there is no rig to export: select first");
  return deform::export_gltf(*mesh_, *cur.rig, keyframes(), cur.skinning, path);
}

Mesh Session::current_mesh() const {
  Mesh mesh = *mesh_;
  const SessionState& cur = state();
  if (!cur.positions || !cur.rig) return mesh;
  // The vertices that moved (resolving may move some of the rest of the mesh too), their
  // normals and their neighbours' made again: as the viewer's scene does.
  std::vector<int> moved;
  for (std::size_t v = 0; v < rest_.size(); ++v)
    if ((*cur.positions)[v] != rest_[v]) moved.push_back(static_cast<int>(v));
  deform::apply_positions(moved, *cur.positions, mesh);
  return mesh;
}

Status Session::choose_interpretation(int k) {
  const SessionState& cur = state();
  if (!cur.selection)
    return make_error("no_selection", "there is no selection to reinterpret: select first");
  if (k == cur.interpretation && k < cur.selection->interpretations) return ok_status();
  return push_selection(selection::interpretation_of(*index_, *cur.selection, k), k,
                        cur.bones_requested);
}

Status Session::undo() {
  if (cursor_ == 0) return make_error("nothing_to_undo", "there is nothing to undo");
  --cursor_;
  return ok_status();
}

Status Session::redo() {
  if (cursor_ + 1 >= history_.size())
    return make_error("nothing_to_redo", "there is nothing to redo");
  ++cursor_;
  return ok_status();
}

}  // namespace sketchbone::session
