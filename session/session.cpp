#include "session/session.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/numeric.h"
#include "core/stage_clock.h"
#include "deform/gltf_export.h"
#include "deform/intersections.h"

namespace sketchbone::session {

Result<std::unique_ptr<Session>> Session::open(const MeshSource& source, Progress* progress) {
  if (!source.builtin.empty()) {
    if (source.builtin_faces < kMinBuiltinFaces || source.builtin_faces > kMaxBuiltinFaces)
      return make_error("invalid_mesh_source", "a bundled shape takes " +
                                                   std::to_string(kMinBuiltinFaces) + " to " +
                                                   std::to_string(kMaxBuiltinFaces) + " faces");
    if (progress) progress->stage("making the " + source.builtin);
    const auto start = std::chrono::steady_clock::now();
    auto shape = make_builtin(source.builtin, {source.builtin_faces});
    if (!shape.ok()) return shape.error();
    LoadReport report;
    report.timings_ms.emplace_back("build", ms_since(start));
    return open(std::make_unique<Mesh>(std::move(shape->mesh)), source, std::move(report), progress);
  }
  LoadOptions options;
  options.progress = progress;
  auto mesh = std::make_unique<Mesh>();  // loaded in place: a mesh is copied, never moved
  auto loaded = load_mesh_into(*mesh, source.path, options);
  if (!loaded.ok()) return loaded.error();
  return open(std::move(mesh), source, std::move(loaded).value(), progress);
}

Result<std::unique_ptr<Session>> Session::open(Mesh mesh, const MeshSource& source,
                                               LoadReport report, Progress* progress) {
  return open(std::make_unique<Mesh>(std::move(mesh)), source, std::move(report), progress);
}

Result<std::unique_ptr<Session>> Session::open(std::unique_ptr<Mesh> mesh, const MeshSource& source,
                                               LoadReport report, Progress* progress) {
  std::unique_ptr<Session> s(new Session());
  s->source_ = source;
  s->load_report_ = std::move(report);
  s->mesh_ = std::move(mesh);
  const auto start = std::chrono::steady_clock::now();
  auto index = index_mesh(*s->mesh_, progress);
  if (!index.ok()) return index.error();
  s->load_report_.timings_ms.emplace_back("index", ms_since(start));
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
  auto posed = index_at(state().positions);  // strokes meet the mesh as it is now posed
  if (!posed.ok()) return posed.error();
  const MeshIndex& index = **posed;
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
    return push_selection(selection::select_one_stroke(index, camera_, request.strokes[0], options),
                          *index.mesh, 0, request.bones, request.root_band);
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
  return push_selection(selection::select_two_strokes(index, views(0), views(1), options),
                        *index.mesh, 0, request.bones, request.root_band);
}

std::vector<Pose> SessionState::poses() const {
  std::vector<Pose> p;
  p.reserve(chains.size());
  for (const Chain& c : chains) p.push_back(c.pose);
  return p;
}

Result<const MeshIndex*> Session::index_at(
    const std::shared_ptr<const std::vector<Eigen::Vector3d>>& positions) {
  if (!positions) return index_.get();
  if (!posed_index_) {  // a copy of the rest mesh and its index, posed from then on
    auto mesh = std::make_unique<Mesh>(*mesh_);
    auto index = index_mesh(*mesh);
    if (!index.ok()) return index.error();
    posed_mesh_ = std::move(mesh);
    posed_index_ = std::make_unique<MeshIndex>(std::move(index).value());
    posed_points_ = rest_;
  }
  if (posed_for_ != positions) {
    // The points that differ from what the posed mesh holds, their normals round them,
    // and the ray-casting tree refitted (not built again). The index keeps the rest
    // mesh's scale (mean edge, size): what a selection measures in mean edges or in model
    // sizes does not depend on how the other limbs are posed.
    std::vector<int> moved;
    for (std::size_t v = 0; v < rest_.size(); ++v)
      if ((*positions)[v] != posed_points_[v]) moved.push_back(static_cast<int>(v));
    deform::apply_positions(moved, *positions, *posed_mesh_);
    for (int v : moved) posed_points_[v] = (*positions)[v];
    posed_for_ = positions;
    if (auto ok = posed_index_->caster.refit(); !ok.ok()) {
      posed_index_.reset();  // made again from the rest the next time
      posed_for_.reset();
      return ok.error();
    }
  }
  return posed_index_.get();
}

Status Session::push_selection(Result<selection::Selection> sel, const Mesh& on,
                               int interpretation, int bones, double root_band,
                               std::optional<int> replace) {
  if (!sel.ok()) return sel.error();
  const SessionState& cur = state();
  Chain chain;
  chain.interpretation = interpretation;
  chain.bones_requested = bones;
  chain.root_band = root_band;
  skeleton::JointOptions joint_options;
  joint_options.bones = bones;
  chain.joints = skeleton::place_joints(*sel, joint_options);
  skeleton::BindOptions bind_options;
  bind_options.root_band = root_band;
  auto rig = skeleton::bind(on, *sel, chain.joints, bind_options);
  if (!rig.ok()) return rig.error();
  if (const skeleton::BoneRoom room = skeleton::bone_room(*sel, chain.joints);
      chain.joints.positions.size() > 2 && room.ratio < 1) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "bone %d is only %.2f times as long as the limb's radius there: a bend at "
                  "its joints folds the skin on their inside; ask for %d bones or fewer",
                  room.bone + 1, room.ratio, room.most_bones);
    sel->warnings.emplace_back(text);
  }
  if (rig->held_beyond_tip) {
    sel->warnings.push_back(
        "the limb is held at both ends: the mesh beyond its end cut joins the rest of the "
        "mesh elsewhere (a loop), so it stays where it is and a pose stretches the limb to it; "
        "select up to where the limb's end is free, or across both joins");
  }
  const deform::SkeletonTree none = deform::empty_tree(rest_.size());
  const deform::SkeletonTree& tree = cur.tree ? *cur.tree : none;
  if (replace) {
    const Chain& old = cur.chains[*replace];
    chain.parent = old.parent;
    chain.made_on = old.made_on;
    chain.made_in = old.made_in;
  } else {
    chain.parent = deform::hanging_bone(tree, *rig);
    chain.made_on = cur.positions;
    chain.made_in =
        deform::motion_of(tree, deform::tree_motions(tree, cur.poses()), chain.parent);
  }
  // Into the rest frame of the bone it hangs from.
  chain.selection = std::make_shared<const selection::Selection>(std::move(sel).value());
  const RigidMotion back = inverse(chain.made_in);
  if (chain.made_in.identity()) {
    chain.bound = chain.selection;
    chain.rig = std::make_shared<const skeleton::Rig>(std::move(rig).value());
  } else {
    chain.bound = std::make_shared<const selection::Selection>(moved_by(*chain.selection, back));
    chain.rig = std::make_shared<const skeleton::Rig>(moved_by(*rig, back));
  }
  chain.pose = Pose::rest(*chain.rig);

  SessionState next = cur;
  next.deform.reset();
  next.resolve.reset();
  next.key_time.reset();
  if (replace) {
    // The tree again from the start, with the new rig in place of the old one; what
    // resolving moved on the old one goes with it.
    if (next.surface_moves) {
      auto moves = std::make_shared<std::vector<Eigen::Vector3d>>(*next.surface_moves);
      for (int v : cur.chains[*replace].rig->vertices) (*moves)[v] = Eigen::Vector3d::Zero();
      next.surface_moves = std::move(moves);
    }
    next.chains[*replace] = std::move(chain);
    deform::SkeletonTree t = none;
    for (const Chain& c : next.chains) t = deform::add_chain(t, c.rig, c.parent, *mesh_);
    next.tree = std::make_shared<const deform::SkeletonTree>(std::move(t));
    next.current = *replace;
    pose_positions(next, *replace, true);
    find_intersections(next);
  } else {
    // A chain made at rest moves nothing: the positions stay as they are.
    next.tree = std::make_shared<const deform::SkeletonTree>(
        deform::add_chain(tree, chain.rig, chain.parent, *mesh_));
    next.chains.push_back(std::move(chain));
    next.current = static_cast<int>(next.chains.size()) - 1;
  }
  push(std::move(next));
  return ok_status();
}

void Session::pose_positions(SessionState& state, int c, bool all) const {
  const deform::SkeletonTree& tree = *state.tree;
  // The vertices that move with chain c.
  const std::vector<int> affected = deform::moving_with(tree, c, tree.moved);
  std::shared_ptr<std::vector<Eigen::Vector3d>> moves;
  if (state.surface_moves) {
    moves = std::make_shared<std::vector<Eigen::Vector3d>>(*state.surface_moves);
    for (int v : affected) (*moves)[v] = Eigen::Vector3d::Zero();
    if (std::all_of(moves->begin(), moves->end(),
                    [](const Eigen::Vector3d& d) { return d == Eigen::Vector3d::Zero(); }))
      moves.reset();
  }
  state.surface_moves = moves;
  // Only what moves with chain c is skinned again; the rest keeps its place (and moves),
  // unless the tree itself changed (`all`).
  deform::SkinOptions options;
  options.method = state.skinning;
  const auto motions = deform::tree_motions(tree, state.poses());
  std::shared_ptr<std::vector<Eigen::Vector3d>> positions;
  if (all) {
    positions = std::make_shared<std::vector<Eigen::Vector3d>>();
    deform::skin_tree(tree, motions, rest_, *positions, options);
    if (moves)
      for (std::size_t v = 0; v < rest_.size(); ++v) (*positions)[v] += (*moves)[v];
  } else {
    positions = std::make_shared<std::vector<Eigen::Vector3d>>(state.positions ? *state.positions
                                                                               : rest_);
    deform::skin_vertices(tree, motions, rest_, affected, *positions, options);
  }
  const bool at_rest = !moves && std::equal(positions->begin(), positions->end(), rest_.begin());
  state.positions = at_rest ? nullptr : std::move(positions);
}

Status Session::choose_chain(int k) {
  const SessionState& cur = state();
  if (cur.chains.empty())
    return make_error("no_selection", "there is no chain to choose: select first");
  if (k < 0 || k >= static_cast<int>(cur.chains.size()))
    return make_error("no_such_chain", "there is no chain " + std::to_string(k) + " (chains 0 to " +
                                           std::to_string(cur.chains.size() - 1) + ")");
  if (k == cur.current) return ok_status();
  SessionState next = cur;
  next.current = k;
  next.deform.reset();
  next.resolve.reset();
  next.key_time.reset();
  push(std::move(next));
  return ok_status();
}

Status Session::deform(const selection::ScreenStroke& target, Skinning skinning,
                       double same_view_deg) {
  const auto t0 = std::chrono::steady_clock::now();
  const SessionState& cur = state();
  if (!cur.chain())
    return make_error("no_selection", "there is no selection to deform: select first");
  if (auto ok = validate_camera(camera_); !ok.ok()) return ok;
  if (auto ok = selection::validate_stroke(camera_, target); !ok.ok()) return ok;
  SessionState next = cur;
  next.resolve.reset();   // a resolution belongs to the state it resolved, not to this one
  next.key_time.reset();  // and a key to the state it marked
  Chain& chain = next.chains[next.current];
  // The chain is fitted in its rest frame: the camera goes there with it.
  const Camera camera = moved_by(camera_, inverse(chain_frame(next, next.current)));
  // A target from nearly the same view replaces the earlier one.
  const Eigen::Vector3d forward = camera_frame(camera).forward;
  std::erase_if(chain.targets, [&](const Target& t) {
    const double c = std::clamp(camera_frame(t.camera).forward.dot(forward), -1.0, 1.0);
    return std::acos(c) / kDeg < same_view_deg;
  });
  chain.targets.push_back({camera, target});
  auto fit = deform::fit_pose(*chain.rig, chain.targets, chain.pose);
  if (!fit.ok()) return fit.error();
  const double fit_ms = ms_since(t0);
  next.skinning = skinning;
  pose_positions(next, next.current, next.skinning != cur.skinning);  // all, when the method changed
  const double skin_ms = ms_since(t0) - fit_ms;
  double resolve_ms = 0;
  std::vector<int> resolved;  // what the resolve moved
  if (auto_resolve_) {
    resolved = resolve_state(next, *auto_resolve_);
    resolve_ms = next.resolve->timings_ms.back().second;
  }
  const double before_intersections_ms = ms_since(t0);
  find_intersections(next);
  const double total_ms = ms_since(t0);
  next.deform = DeformReport{next.current, 0, 1, 1, *fit, {{"fit", fit_ms}, {"skin", skin_ms}}, {}};
  measure_skin(next, *next.deform, resolved);
  if (fit->gave_way >= 0) {
    const deform::ViewFit& v = fit->views[fit->gave_way];
    char text[320];
    std::snprintf(text, sizeof text,
                  "the targets of the %zu views cannot all be met: view %d (oldest first) gave "
                  "way from %.2f to %.2f px, and the newest is %.2f px off; draw the target so "
                  "that it agrees with the earlier views, or draw it again from the view that "
                  "gave way to replace that one",
                  fit->views.size(), fit->gave_way + 1, v.rms_px_before, v.rms_px, fit->rms_px);
    next.deform->warnings.emplace_back(text);
  }
  if (auto_resolve_) next.deform->timings_ms.emplace_back("resolve", resolve_ms);
  next.deform->timings_ms.emplace_back("intersections", total_ms - before_intersections_ms);
  next.deform->timings_ms.emplace_back("total", total_ms);
  push(std::move(next));
  return ok_status();
}

void Session::measure_skin(const SessionState& state, DeformReport& report,
                           const std::vector<int>& also_moved) const {
  if (!state.positions || !state.tree) return;
  const auto& p = *state.positions;
  const deform::SkeletonTree& tree = *state.tree;
  const auto motions = deform::tree_motions(tree, state.poses());
  // The faces that move with the current chain (its own and its descendants'): what this
  // deform or resolve posed, not what other chains did before it.
  std::vector<int> faces;
  for (std::size_t d = 0; d < tree.chains.size(); ++d)
    if (tree.descends_from(static_cast<int>(d), state.current)) {
      const auto& own = tree.chains[d].rig->faces;
      faces.insert(faces.end(), own.begin(), own.end());
    }
  // (and those around what a resolve moved, the rest's skin it pushed included)
  for (int v : also_moved)
    for (auto f : mesh_->vf_range(VertexHandle(v))) faces.push_back(f.idx());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (int f : faces) {
    const auto c = face_corners(*mesh_, FaceHandle(f));
    std::array<int, 3> v{};
    int k = 0;
    for (auto w : mesh_->fv_range(FaceHandle(f))) v[k++] = w.idx();
    // The way the face's heaviest bone turned it.
    int bone = -1;
    double most = -1;
    for (const deform::Share* s = tree.begin(v[0]); s != tree.end(v[0]); ++s)
      if (s->weight > most) {
        most = s->weight;
        bone = s->bone;
      }
    const Eigen::Vector3d rest_n = (c[1] - c[0]).cross(c[2] - c[0]);
    const Eigen::Vector3d turned = bone < 0 ? rest_n : motions[bone].turn(rest_n);
    const Eigen::Vector3d posed_n = (p[v[1]] - p[v[0]]).cross(p[v[2]] - p[v[0]]);
    report.turned_over_faces += posed_n.dot(turned) < 0;
    for (int i = 0; i < 3; ++i) {
      const int a = v[i], b = v[(i + 1) % 3];
      const double rest_len = (rest_[a] - rest_[b]).norm();
      if (rest_len > 0) {
        const double ratio = (p[a] - p[b]).norm() / rest_len;
        report.max_edge_stretch = std::max(report.max_edge_stretch, ratio);
        report.min_edge_ratio = std::min(report.min_edge_ratio, ratio);
      }
    }
  }
  char text[200];
  if (report.turned_over_faces > 0) {
    std::snprintf(text, sizeof text,
                  "the pose turned %d faces of the skin over: bend less at one joint, or "
                  "select the limb with more bones",
                  report.turned_over_faces);
    report.warnings.emplace_back(text);
  }
  if (report.max_edge_stretch >= 2) {
    std::snprintf(text, sizeof text,
                  "the pose stretched an edge of the skin to %.2f times its length: bend "
                  "less at the limb's root, or select the limb from farther into the body",
                  report.max_edge_stretch);
    report.warnings.emplace_back(text);
  }
  if (report.min_edge_ratio <= 0.1) {
    std::snprintf(text, sizeof text,
                  "an edge of the skin was squashed to %.3f of its length (a face all but "
                  "flat): bend less there (after a resolve: or resolve without the surface stage)",
                  report.min_edge_ratio);
    report.warnings.emplace_back(text);
  }
}

RigidMotion Session::chain_frame(const SessionState& state, int c) const {
  const Chain& chain = state.chains[c];
  if (chain.parent.chain < 0) return {};
  // The parent's bones' motions, from the root of the tree down to it.
  const deform::SkeletonTree& tree = *state.tree;
  return deform::motion_of(tree, deform::tree_motions(tree, state.poses()), chain.parent);
}

std::vector<Eigen::Vector3d> Session::chain_joints(const SessionState& state, int c) const {
  const RigidMotion frame = chain_frame(state, c);
  auto joints = deform::posed_joints(*state.chains[c].rig, state.chains[c].pose);
  for (auto& j : joints) j = frame.apply(j);
  return joints;
}

const deform::Resolver& Session::resolver_for(const std::shared_ptr<const skeleton::Rig>& rig,
                                              const selection::Selection& bound) {
  if (resolver_rig_ != rig) {
    resolver_ = std::make_unique<deform::Resolver>(index_->device, *mesh_, bound, *rig);
    resolver_rig_ = rig;
  }
  return *resolver_;
}

void Session::find_intersections(SessionState& state) {
  state.intersecting_faces.reset();
  if (!state.positions || !state.tree) return;
  const auto& positions = *state.positions;
  // Where one chain hangs from the rest and only its vertices moved, the resolver's test
  // of its faces against the rest (its BVH built once) is the whole answer; otherwise
  // (several chains, or a resolution's surface stage moved others too) the faces with a
  // moved corner are tested against the whole mesh.
  bool rig_only = state.chains.size() == 1;
  if (rig_only) {
    std::vector<char> in_rig(positions.size(), 0);
    for (int v : state.chains[0].rig->vertices) in_rig[v] = 1;
    for (std::size_t v = 0; v < positions.size() && rig_only; ++v)
      rig_only = in_rig[v] || positions[v] == rest_[v];
  }
  std::vector<std::pair<int, int>> pairs;
  if (rig_only) {
    pairs = resolver_for(state.chains[0].rig, *state.chains[0].bound).new_face_pairs(positions);
  } else {
    // Where only the tree's vertices moved, its faces are tested against the rest, whose
    // BVH is built once per tree; otherwise every face with a moved corner.
    const deform::SkeletonTree& tree = *state.tree;
    std::vector<char> in_tree(positions.size(), 0);
    for (int v : tree.moved) in_tree[v] = 1;
    bool tree_only = true;
    for (std::size_t v = 0; v < positions.size() && tree_only; ++v)
      tree_only = in_tree[v] || positions[v] == rest_[v];
    if (tree_only) {
      if (intersections_tree_ != state.tree) {
        intersections_ =
            std::make_unique<deform::SelfIntersections>(index_->device, *mesh_, tree.faces);
        intersections_tree_ = state.tree;
      }
      pairs = intersections_->new_pairs(positions);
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
  }
  std::vector<int> faces;
  for (const auto& [f, g] : pairs) faces.insert(faces.end(), {f, g});
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  state.intersecting_faces = std::make_shared<const std::vector<int>>(std::move(faces));
}

bool Session::shared_with_other_bones(const SessionState& state, int c) const {
  const deform::SkeletonTree& tree = *state.tree;
  const int first = tree.first_bone[c], bones = state.chains[c].rig->bones();
  const int parent = tree.global_bone(state.chains[c].parent);
  for (int v : state.chains[c].rig->vertices)
    for (const deform::Share* s = tree.begin(v); s != tree.end(v); ++s)
      if (s->weight > 0 && s->bone != parent && (s->bone < first || s->bone >= first + bones))
        return true;
  return false;
}

std::vector<int> Session::resolve_state(SessionState& state, const ResolveOptions& options) {
  const int c = state.current;
  const Chain& chain = state.chains[c];
  const RigidMotion frame = chain_frame(state, c), back = inverse(frame);
  const std::vector<Eigen::Vector3d>& now = state.positions ? *state.positions : rest_;
  // The mesh as posed with this chain at rest (its surface moves and its children's
  // dropped), in the chain's rest frame: what the chain's limb moves against.
  SessionState at_rest = state;
  at_rest.chains[c].pose = Pose::rest(*chain.rig);
  pose_positions(at_rest, c);
  std::vector<Eigen::Vector3d> base = at_rest.positions ? *at_rest.positions : rest_;
  std::vector<Eigen::Vector3d> positions = now;
  if (!frame.identity()) {
    for (auto& p : base) p = back.apply(p);
    for (auto& p : positions) p = back.apply(p);
  }
  const std::vector<Eigen::Vector3d> input = positions;
  ResolveOptions o = options;
  o.skin.method = state.skinning;
  // Where other bones share the chain's vertices (the thigh's at the knee of a lower leg
  // nested in the leg, a child chain's beyond its tip), the chain's own weights do not
  // skin them as the tree does: the resolver skins a pose of the chain by the tree, so
  // what it judges is the mesh the session shows.
  if (shared_with_other_bones(state, c)) {
    // (only the rig's vertices a bone of this chain or of one hanging from it moves: the
    // others keep where they are, an earlier resolve's moves included)
    std::vector<int> moving = deform::moving_with(*state.tree, c, chain.rig->vertices);
    o.skin_pose = [this, tree = state.tree, moving = std::move(moving), poses = state.poses(), c,
                   back, method = state.skinning,
                   world = std::vector<Eigen::Vector3d>()](const Pose& p,
                                                           std::vector<Eigen::Vector3d>& out) mutable {
      poses[c] = p;
      if (world.size() != rest_.size()) world = rest_;
      deform::SkinOptions skinning;
      skinning.method = method;
      deform::skin_vertices(*tree, deform::tree_motions(*tree, poses), rest_, moving, world,
                            skinning);
      for (int v : moving) out[v] = back.apply(world[v]);
    };
  }
  Pose pose = chain.pose;
  if (base == rest_) {
    state.resolve = resolver_for(chain.rig, *chain.bound).resolve(chain.targets, pose, positions, o);
  } else {
    Mesh around = *mesh_;
    std::vector<int> every(rest_.size());
    std::iota(every.begin(), every.end(), 0);
    deform::apply_positions(every, base, around);  // its points and normals
    const deform::Resolver resolver(index_->device, around, *chain.bound, *chain.rig);
    state.resolve = resolver.resolve(chain.targets, pose, positions, o);
  }
  // What the surface stage moved: beyond the resolver's own skin of the pose it ended with
  // (what it left alone keeps the moves it had). Those moves go on top of the tree's skin
  // of the new pose, turned to where the chain is drawn.
  std::vector<Eigen::Vector3d> skinned = base;
  if (o.skin_pose) {
    o.skin_pose(pose, skinned);
  } else {
    deform::skin(*chain.rig, pose, base, skinned, o.skin);
  }
  std::vector<Eigen::Vector3d> moves(rest_.size(), Eigen::Vector3d::Zero());
  std::vector<int> moved;  // what the resolve moved
  for (std::size_t v = 0; v < rest_.size(); ++v) {
    if (positions[v] != input[v]) {
      moves[v] = frame.turn(positions[v] - skinned[v]);
      moved.push_back(static_cast<int>(v));
    } else if (state.surface_moves) {
      moves[v] = (*state.surface_moves)[v];
    }
  }
  state.chains[c].pose = pose;
  state.surface_moves.reset();
  pose_positions(state, c, true);  // the tree's skin of every vertex at the new pose
  auto resolved = std::make_shared<std::vector<Eigen::Vector3d>>(
      state.positions ? *state.positions : rest_);
  bool any = false;
  for (std::size_t v = 0; v < rest_.size(); ++v)
    if (moves[v] != Eigen::Vector3d::Zero()) {
      (*resolved)[v] += moves[v];
      any = true;
    }
  state.surface_moves =
      any ? std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(moves)) : nullptr;
  state.positions = std::move(resolved);
  DeformReport skin_now;
  measure_skin(state, skin_now, moved);
  state.resolve->turned_over_faces = skin_now.turned_over_faces;
  state.resolve->max_edge_stretch = skin_now.max_edge_stretch;
  state.resolve->min_edge_ratio = skin_now.min_edge_ratio;
  return moved;
}

Status Session::resolve_intersections(const ResolveOptions& options) {
  const SessionState& cur = state();
  if (!cur.chain())
    return make_error("no_selection", "there is nothing deformed to resolve: select first");
  SessionState next = cur;
  next.key_time.reset();  // a key marks the state it was given, not this one
  resolve_state(next, options);
  find_intersections(next);
  push(std::move(next));
  return ok_status();
}

std::size_t Session::animation_start() const {
  const SessionState& cur = state();
  auto same_chains = [&](const SessionState& s) {
    if (s.chains.size() > cur.chains.size()) return false;
    for (std::size_t k = 0; k < s.chains.size(); ++k)
      if (s.chains[k].rig != cur.chains[k].rig) return false;
    return true;
  };
  std::size_t first = cursor_;
  while (first > 0 && same_chains(history_[first - 1])) --first;
  return first;
}

std::vector<Keyframe> Session::keyframes() const {
  const SessionState& cur = state();
  std::vector<Keyframe> keys;
  if (!cur.tree) return keys;
  const std::size_t first = animation_start();
  bool keyed = false;
  for (std::size_t i = first; i <= cursor_; ++i) keyed |= history_[i].key_time.has_value();
  auto keyframe = [&](const SessionState& s, double time) {
    Keyframe key;
    key.time = time;
    for (std::size_t k = 0; k < cur.chains.size(); ++k)
      key.poses.push_back(k < s.chains.size() ? s.chains[k].pose : Pose::rest(*cur.chains[k].rig));
    if (s.surface_moves) key.surface_moves = *s.surface_moves;
    return key;
  };
  if (keyed) {
    for (std::size_t i = first; i <= cursor_; ++i)
      if (history_[i].key_time) keys.push_back(keyframe(history_[i], *history_[i].key_time));
    return keys;
  }
  keys.push_back(keyframe(SessionState{}, 0));
  for (std::size_t i = first; i <= cursor_; ++i)
    if (history_[i].deform) keys.push_back(keyframe(history_[i], static_cast<double>(keys.size())));
  return keys;
}

std::optional<double> Session::last_key_time() const {
  const std::size_t first = animation_start();
  for (std::size_t i = cursor_ + 1; i-- > first;)
    if (history_[i].key_time) return history_[i].key_time;
  return std::nullopt;
}

Status Session::key(double time_s) {
  const SessionState& cur = state();
  if (!cur.chain()) return make_error("no_selection", "there is no pose to key: select first");
  if (!std::isfinite(time_s) || time_s < 0)
    return make_error("invalid_key_time", "a key's time is a number of seconds, 0 or more");
  // (after it in single precision too: glTF stores the times as floats)
  if (const auto last = last_key_time();
      last && !(static_cast<float>(time_s) > static_cast<float>(*last)))
    return make_error("invalid_key_time", "a key's time must come after the last key's (" +
                                              std::to_string(*last) + " s)");
  SessionState next = cur;
  next.key_time = time_s;
  push(std::move(next));
  return ok_status();
}

Status Session::export_gltf(const std::string& path) const {
  const SessionState& cur = state();
  if (!cur.tree) return make_error("no_selection", "there is no rig to export: select first");
  return deform::export_gltf(*mesh_, *cur.tree, keyframes(), cur.skinning, path);
}

Mesh Session::current_mesh() const {
  Mesh mesh = *mesh_;
  const SessionState& cur = state();
  if (!cur.positions) return mesh;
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
  const Chain* chain = cur.chain();
  if (!chain)
    return make_error("no_selection", "there is no selection to reinterpret: select first");
  if (k == chain->interpretation && k < chain->selection->interpretations) return ok_status();
  for (const Chain& c : cur.chains)
    if (c.parent.chain == cur.current)
      return make_error("chain_has_children",
                        "this chain has chains nested in it, bound to its bones: undo them, or "
                        "reinterpret before nesting");
  auto on = index_at(chain->made_on);
  if (!on.ok()) return on.error();
  return push_selection(selection::interpretation_of(**on, *chain->selection, k), *(*on)->mesh, k,
                        chain->bones_requested, chain->root_band, cur.current);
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
