#pragma once
// The session engine that `sketchbone run` and the viewer share: a mesh, the current
// camera, and a history of states (selections, later deformations) with undo and redo.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/mesh_index.h"
#include "core/shapes.h"
#include "deform/gltf_export.h"
#include "deform/intersections.h"
#include "deform/pose_fit.h"
#include "deform/resolve.h"
#include "deform/skeleton_tree.h"
#include "deform/skinning.h"
#include "selection/one_stroke.h"
#include "selection/selection.h"
#include "selection/two_stroke.h"
#include "skeleton/joints.h"
#include "skeleton/rig.h"

namespace sketchbone::session {

using deform::Keyframe;
using deform::Pose;
using deform::ResolveOptions;
using deform::ResolveReport;
using deform::Skinning;
using deform::Target;

/// A bundled shape is made with this many faces, at least and at most (5 million faces
/// take about 2.4 GB and 45 s to make and index).
inline constexpr int kMinBuiltinFaces = 100;
inline constexpr int kMaxBuiltinFaces = 5'000'000;

/// Where a session's mesh comes from: a file, or a bundled shape.
struct MeshSource {
  std::string path;     // a mesh file, or
  std::string builtin;  // the name of a bundled shape (builtin_shape_names())
  int builtin_faces = 20000;
};

/// What the last deformation measured.
struct DeformReport {
  int chain = 0;  // the chain it posed
  // The skin's health where the pose moved it (the faces of the chain posed and of those
  // hanging from it): faces turned over against the way their bone turned them, and the
  // largest and smallest ratios of an edge's posed length to its rest length.
  int turned_over_faces = 0;
  double max_edge_stretch = 1;
  double min_edge_ratio = 1;
  deform::FitReport fit;
  std::vector<std::pair<std::string, double>> timings_ms;  // fit, skin, [resolve], intersections, total
  std::vector<std::string> warnings;  // the skin turned over, stretched to twice or more, or an
                                      // edge squashed to a tenth or less
};

/// One limb of the character's skeleton: a selection, its rig and its pose. A chain is
/// bound in the rest mesh's frame; one made on a posed limb (nested in another chain) is
/// taken back into the rest frame of the bone it hangs from, and its pose and targets live
/// in that frame, so it follows when that bone is posed again.
struct Chain {
  // As made: on the mesh as it was posed then, what the person saw (reports show it).
  std::shared_ptr<const selection::Selection> selection;
  skeleton::Joints joints;  // of `selection`
  // The same in the rest frame: what the rig is bound to.
  std::shared_ptr<const selection::Selection> bound;
  std::shared_ptr<const skeleton::Rig> rig;
  deform::BoneRef parent;  // the bone it hangs from (chain -1: the rest of the mesh)
  int interpretation = 0;
  int bones_requested = 0;  // as the select step asked (0: automatic)
  double root_band = skeleton::BindOptions().root_band;  // as the select step asked
  Pose pose;                // its own, on top of its parent bone's motion
  std::vector<Target> targets;  // oldest first; cameras moved into the rest frame
  // The mesh it was selected on (null: the rest mesh) and the parent bone's motion then
  // (rest frame to that mesh): what another interpretation is assembled on.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> made_on;
  RigidMotion made_in;
};

/// One state of the history: the character's chains and their poses, the skinned
/// positions, and what the step that made it measured. Selections, rigs, the skeleton tree
/// and positions are shared between states, never modified, so a step copies none of them.
struct SessionState {
  std::vector<Chain> chains;  // in the order made; a parent before its children
  int current = -1;           // the chain later deform, interpretation and resolve steps act on
  std::shared_ptr<const deform::SkeletonTree> tree;               // null: no chain yet
  std::shared_ptr<const std::vector<Eigen::Vector3d>> positions;  // null: the rest mesh
  // What resolving moved beyond what skinning puts there, per vertex (null: nothing): kept
  // until a deform poses a chain that moves the vertex.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> surface_moves;
  std::optional<DeformReport> deform;
  std::optional<ResolveReport> resolve;  // the intersections resolved in this state
  // The faces of the self-intersections `positions` make that the rest mesh lacks (sorted;
  // null at rest).
  std::shared_ptr<const std::vector<int>> intersecting_faces;
  // Set by a key step: this state is a keyframe of the animation at this time (seconds).
  std::optional<double> key_time;
  Skinning skinning = Skinning::kDualQuaternion;  // how the positions were skinned

  /// The current chain, or null before the first selection.
  const Chain* chain() const { return current < 0 ? nullptr : &chains[current]; }
  /// Every chain's pose, in chain order.
  std::vector<Pose> poses() const;
};

struct SelectRequest {
  std::vector<selection::ScreenStroke> strokes;  // one or two, through the current camera
  /// Per stroke, when not empty: it was drawn while the view turned, part by part through
  /// these cameras (its entry in `strokes` is then unused). Two strokes only.
  std::vector<std::vector<selection::StrokeView>> turning;
  std::optional<selection::OneStrokeMethod> method;     // one stroke (two strokes: kDp only)
  std::optional<selection::EndPlaneMethod> end_planes;  // two strokes
  int anchors = 0;                                      // 0: automatic
  selection::Weights weights;                           // overrides of the defaults
  std::optional<selection::JointAlphaBeta> alpha;       // one stroke, dp
  std::optional<bool> prune;                            // one stroke, dp: seed §4.5's pruning
  int bones = 0;                                        // bones of the rig; 0: automatic
  // How far past the root cut the first bone reaches into the rest of the mesh, in root-cut
  // radii (skeleton::BindOptions::root_band); 0: the rest of the mesh stays still.
  double root_band = skeleton::BindOptions().root_band;
};

class Session {
 public:
  /// Loads the mesh and builds its index, telling `progress` how far it is (the load
  /// report's timings_ms gain "index"). @return the session, or the loader's Error
  static Result<std::unique_ptr<Session>> open(const MeshSource& source, Progress* progress = nullptr);
  /// A session on a mesh already made (its source names it for reports and outputs).
  /// @return the session, or Error{ray_caster_failed}
  static Result<std::unique_ptr<Session>> open(Mesh mesh, const MeshSource& source,
                                               LoadReport report = {}, Progress* progress = nullptr);
  /// The same, taking the mesh over without copying it.
  static Result<std::unique_ptr<Session>> open(std::unique_ptr<Mesh> mesh, const MeshSource& source,
                                               LoadReport report = {}, Progress* progress = nullptr);

  const Mesh& mesh() const { return *mesh_; }
  const MeshIndex& index() const { return *index_; }  // over the rest mesh
  const LoadReport& load_report() const { return load_report_; }
  const Camera& camera() const { return camera_; }
  const SessionState& state() const { return history_[cursor_]; }
  const std::string& mesh_path() const { return source_.path; }

  /// @return ok, or Error{invalid_camera}
  Status set_camera(const Camera& camera);
  /// Selects through the current camera on the mesh as it is now posed, and pushes a
  /// state with one more chain, the current one: it hangs from the bone of an earlier chain
  /// that carries its root (deform/skeleton_tree.h), or from the rest of the mesh; every
  /// earlier chain keeps its pose. @return ok, or the selection's Error
  Status select(const SelectRequest& request);
  /// Makes chain k the current one. @return ok, or Error{no_selection | no_such_chain}
  Status choose_chain(int k);
  /// Switches the current chain's selection to its k-th interpretation (its pose back at
  /// rest). @return ok, or Error{no_selection | no_such_interpretation | chain_has_children}
  Status choose_interpretation(int k);
  /// Poses the current chain so that, seen through the current camera, its skeleton
  /// follows the target stroke; the chain's targets from other views stay, one from nearly
  /// the same view (within `same_view_deg`) replaces the earlier one. Its children follow.
  /// @return ok, or Error{no_selection | invalid_stroke | invalid_camera}
  Status deform(const selection::ScreenStroke& target,
                Skinning skinning = Skinning::kDualQuaternion, double same_view_deg = 20);
  /// Detects the self-intersections the current chain's pose makes with the mesh as posed
  /// (other chains included) and moves the offending parts apart (deform/resolve.h); pushes
  /// the resolved state, whose `resolve` says what was found before and after.
  /// @return ok, or Error{no_selection}
  Status resolve_intersections(const ResolveOptions& options = {});
  /// With options, every later deformation resolves its intersections at once (its state's
  /// `resolve` holds the report); without, none does (the default).
  void set_auto_resolve(std::optional<ResolveOptions> options) { auto_resolve_ = options; }
  const std::optional<ResolveOptions>& auto_resolve() const { return auto_resolve_; }
  /// @return ok, or Error{nothing_to_undo | nothing_to_redo}
  Status undo();
  Status redo();
  /// The mesh as it is now: the rest mesh with every chain's pose applied.
  Mesh current_mesh() const;
  /// The motion of the bone chain c of `state` hangs from (the identity for the rest): it
  /// takes the chain's rest frame to where the chain is drawn.
  RigidMotion chain_frame(const SessionState& state, int c) const;
  /// Chain c's posed joints in `state`, root first, where they are drawn.
  std::vector<Eigen::Vector3d> chain_joints(const SessionState& state, int c) const;
  /// The animation so far, each keyframe posing every chain (a chain not made yet at rest)
  /// with the moves resolving's surface stage left in it: without key steps, the rest pose
  /// at 0 s, then one per deformation a second apart; with them, the keyed states at their
  /// times (what undo left out is not among them). Choosing another interpretation starts
  /// the animation again.
  std::vector<Keyframe> keyframes() const;
  /// Marks the whole character's current pose as a keyframe at `time_s` seconds (the key
  /// step): once the animation has one, it is its keys alone. @return ok, or
  /// Error{no_selection | invalid_key_time (not finite, below 0, or not after the last key)}
  Status key(double time_s);
  /// The time of the animation's last key up to the current state, if it has one.
  std::optional<double> last_key_time() const;
  /// Writes the rest mesh, the skeleton tree and the keyframes as glTF 2.0.
  /// @return ok, or Error{no_selection | unsupported_format | write_failed}
  Status export_gltf(const std::string& path) const;

 private:
  Session() = default;
  void push(SessionState state);
  /// The index of the mesh at `positions` (null: the rest mesh's): one posed copy of the
  /// mesh, its moved points updated and its tree refitted. @return it, or
  /// Error{ray_caster_failed}
  Result<const MeshIndex*> index_at(const std::shared_ptr<const std::vector<Eigen::Vector3d>>& positions);
  /// Pushes a state with the selection as a new chain, or in place of chain `replace`.
  /// @return ok, or its error
  Status push_selection(Result<selection::Selection> sel, const Mesh& on, int interpretation,
                        int bones, double root_band, std::optional<int> replace = std::nullopt);
  /// Skins state.positions again after chain c's pose changed: the vertices its bones (and
  /// its children's) move, with the surface moves there dropped; with `all` (the tree
  /// changed), every vertex.
  void pose_positions(SessionState& state, int c, bool all = false) const;
  /// Resolves the current chain of `state` in place.
  // @return the vertices the resolve moved (beyond the chain's skin of its pose)
  std::vector<int> resolve_state(SessionState& state, const ResolveOptions& options);
  // Whether a bone other than chain c's own and the one it hangs from has a share of one
  // of its rig's vertices (so the rig's own weights do not skin them as the tree does).
  bool shared_with_other_bones(const SessionState& state, int c) const;
  /// The resolver of a rig on the rest mesh, made the first time it is asked for.
  const deform::Resolver& resolver_for(const std::shared_ptr<const skeleton::Rig>& rig,
                                       const selection::Selection& bound);
  /// The skin's health after a deform: turned-over faces, the largest edge stretch.
  // The skin's health over the faces the current chain (and those hanging from it) moves,
  // and those with a corner among `also_moved`.
  void measure_skin(const SessionState& state, DeformReport& report,
                    const std::vector<int>& also_moved = {}) const;
  /// Sets state.intersecting_faces from its positions (after every change of them).
  void find_intersections(SessionState& state);
  /// The first state of the current animation: the earliest from which every state's
  /// chains are the current state's (the same rigs).
  std::size_t animation_start() const;

  MeshSource source_;
  std::unique_ptr<Mesh> mesh_;
  LoadReport load_report_;
  std::unique_ptr<MeshIndex> index_;
  std::vector<Eigen::Vector3d> rest_;  // the rest mesh's points
  Camera camera_;
  std::vector<SessionState> history_{SessionState{}};
  std::size_t cursor_ = 0;
  std::optional<ResolveOptions> auto_resolve_;
  std::shared_ptr<const skeleton::Rig> resolver_rig_;  // the rig the resolver was made for
  std::unique_ptr<deform::Resolver> resolver_;
  // The self-intersection test of a tree's faces against the rest (made once per tree).
  std::shared_ptr<const deform::SkeletonTree> intersections_tree_;
  std::unique_ptr<deform::SelfIntersections> intersections_;
  // The mesh as posed and its index (selections are made on it), kept and refitted as the
  // positions change; posed_points_ are its points, posed_for_ the positions they are.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> posed_for_;
  std::unique_ptr<Mesh> posed_mesh_;
  std::unique_ptr<MeshIndex> posed_index_;
  std::vector<Eigen::Vector3d> posed_points_;
};

}  // namespace sketchbone::session
