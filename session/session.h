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
#include "deform/pose_fit.h"
#include "deform/resolve.h"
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
  deform::FitReport fit;
  std::vector<std::pair<std::string, double>> timings_ms;  // fit, skin, [resolve], intersections, total
};

/// One state of the history. A selection binds a rig; each deformation adds a pose, the
/// targets still in force and the skinned positions. Selections, rigs and positions are
/// shared between states, never modified, so a deformation copies none of them.
struct SessionState {
  std::shared_ptr<const selection::Selection> selection;  // shared by the states after it
  std::optional<skeleton::Joints> joints;
  int interpretation = 0;
  int bones_requested = 0;  // as the select step asked (0: automatic)
  std::shared_ptr<const skeleton::Rig> rig;
  Pose pose;
  std::vector<Target> targets;                                    // oldest first
  std::shared_ptr<const std::vector<Eigen::Vector3d>> positions;  // null: the rest mesh
  std::optional<DeformReport> deform;
  std::optional<ResolveReport> resolve;           // the intersections resolved in this state
  // The faces of the self-intersections `positions` make that the rest mesh lacks (sorted;
  // null at rest).
  std::shared_ptr<const std::vector<int>> intersecting_faces;
  // Set by a key step: this state is a keyframe of the animation at this time (seconds).
  std::optional<double> key_time;
  Skinning skinning = Skinning::kDualQuaternion;  // how the positions were skinned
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
};

class Session {
 public:
  /// Loads the mesh and builds its index. @return the session, or the loader's Error
  static Result<std::unique_ptr<Session>> open(const MeshSource& source);
  /// A session on a mesh already made (its source names it for reports and outputs).
  /// @return the session, or Error{ray_caster_failed}
  static Result<std::unique_ptr<Session>> open(Mesh mesh, const MeshSource& source,
                                               LoadReport report = {});

  const Mesh& mesh() const { return *mesh_; }
  const MeshIndex& index() const { return *index_; }  // over the rest mesh
  const LoadReport& load_report() const { return load_report_; }
  const Camera& camera() const { return camera_; }
  const SessionState& state() const { return history_[cursor_]; }
  const std::string& mesh_path() const { return source_.path; }

  /// @return ok, or Error{invalid_camera}
  Status set_camera(const Camera& camera);
  /// Selects through the current camera and pushes the result onto the history.
  /// @return ok, or the selection's Error
  Status select(const SelectRequest& request);
  /// Switches the current selection to its k-th interpretation.
  /// @return ok, or Error{no_selection | no_such_interpretation}
  Status choose_interpretation(int k);
  /// Poses the selected limb so that, seen through the current camera, its skeleton
  /// follows the target stroke; targets from other views stay, one from nearly the same
  /// view (within `same_view_deg`) replaces the earlier one.
  /// @return ok, or Error{no_selection | invalid_stroke | invalid_camera}
  Status deform(const selection::ScreenStroke& target,
                Skinning skinning = Skinning::kDualQuaternion, double same_view_deg = 20);
  /// Detects the current deformation's self-intersections and moves the offending parts
  /// apart (deform/resolve.h); pushes the resolved state, whose `resolve` says what was
  /// found before and after.
  /// @return ok, or Error{no_selection}
  Status resolve_intersections(const ResolveOptions& options = {});
  /// With options, every later deformation resolves its intersections at once (its state's
  /// `resolve` holds the report); without, none does (the default).
  void set_auto_resolve(std::optional<ResolveOptions> options) { auto_resolve_ = options; }
  const std::optional<ResolveOptions>& auto_resolve() const { return auto_resolve_; }
  /// @return ok, or Error{nothing_to_undo | nothing_to_redo}
  Status undo();
  Status redo();
  /// The mesh as it is now: the rest mesh with the current deformation applied.
  Mesh current_mesh() const;
  /// The poses of the current selection so far, each with the moves resolving's surface
  /// stage made in it: without key steps, the rest pose at 0 s, then one per deformation a
  /// second apart; with them, the keyed states at their times (what undo left out is not
  /// among them).
  std::vector<Keyframe> keyframes() const;
  /// Marks the current pose as a keyframe at `time_s` seconds (the key step): once the rig
  /// has one, its animation is its keys alone. @return ok, or Error{no_selection |
  /// invalid_key_time (not finite, below 0, or not after the rig's last key)}
  Status key(double time_s);
  /// The time of the current rig's last key up to the current state, if it has one.
  std::optional<double> last_key_time() const;
  /// Writes the rest mesh, the current rig and its keyframes as glTF 2.0.
  /// @return ok, or Error{no_selection | unsupported_format | write_failed}
  Status export_gltf(const std::string& path) const;

 private:
  Session() = default;
  void push(SessionState state);
  /// Pushes a new selection (with its joints) onto the history. @return ok, or its error
  Status push_selection(Result<selection::Selection> sel, int interpretation = 0, int bones = 0);
  /// Resolves `state` in place. The resolver is made once per rig.
  void resolve_state(SessionState& state, const ResolveOptions& options);
  /// The resolver of the state's rig, made the first time it is asked for.
  const deform::Resolver& resolver_for(const SessionState& state);
  /// Sets state.intersecting_faces from its positions (after every change of them).
  void find_intersections(SessionState& state);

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
};

}  // namespace sketchbone::session
