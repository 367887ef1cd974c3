#pragma once
// Resolving the self-intersections a pose made (seed §6: "moving the offending parts of
// the mesh away from each other"), in two stages.
//  1. At the pose: the fit is solved again with contacts (pose_fit's Contact) that keep the
//     posed cut cylinder out of the rest of the mesh it entered and out of itself where it
//     folds, then blended back toward the fitted pose as far as needed to keep the target
//     fit within a budget of pixels: the pose resolves what it can without leaving the
//     person's stroke.
//  2. At the surface: what is left is pushed apart. The rest of the mesh inside the posed
//     cylinder goes to its surface; where the exact test still finds pairs, the side that
//     yields is pushed further each pass — the rest of the mesh out of the limb where a
//     segment holds it, the limb toward its own axis where none does, in a fold the part
//     farther along the limb off the other's axis, and at a crease (the inside of a sharp
//     bend, or where limb and body join) both sides smoothed. Each move is spread to its
//     neighbours by a smooth fall-off and relaxed so no crease is left. The passes stop
//     when the exact test finds no new pair, at a pass limit or after stall_passes without
//     fewer pairs (reported, never silent), and end in the state with the fewest pairs and
//     no triangle turned over. Before the pushes, the creases of sharply bent joints are
//     pressed against their contact planes and the limb off the rest of the mesh it
//     entered (resolve.cpp's crease_stage), where that leaves fewer pairs. After the press
//     and after the pushes, the faces the skin turned over are turned back where that adds
//     no pair (resolve.cpp's turn_back), and pleats left (the skin folded over itself a
//     few rings of edges apart) are smoothed out where that leaves fewer pairs
//     (smooth_pleats). Last, where nothing is left and `meet` asks, the skin that went into
//     another part is brought to meet it (meet.h), a round at a time, each judged as the
//     stages are.

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "deform/cut_cylinders.h"
#include "deform/meet.h"
#include "deform/pose_fit.h"
#include "deform/skinning.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

/// What the detection finds in one state of the mesh.
struct ContactMeasure {
  int intersecting_face_pairs = 0;  // new pairs: the input's own are not counted
  int penetrating_vertices = 0;     // vertices of the rest of the mesh inside the limb
  int folds = 0;                    // segment pairs of the limb that overlap
  double max_depth = 0;             // deepest penetration, world units
  int carried_from_rest = 0;        // of the new pairs, the rest mesh's own crossings carried
                                    // along (CarriedFromInput, intersections.h)
};

/// The most stage-2 passes a resolution may ask for (each is a detection over the posed
/// limb: a thousand take some seconds on a real limb).
inline constexpr int kMaxResolvePasses = 1000;

struct ResolveOptions {
  bool pose = true;            // stage 1
  bool surface = true;         // stage 2
  double max_fit_loss_px = 3;  // stage 1 gives up at most this much of any view's rms fit
  double clearance = 1.05;     // stage 1 keeps this multiple of the ring radius clear, and
                               // stage 2 pushes the rest of the mesh out to it
  double pose_clearance = 0;   // stage 1's alone, where more than 0 (Resolver::resolve
                               // tries wider ones where a resolve leaves pairs)
  double pose_twist = 0.2;     // stage 1's fit: per radian of turn about a bone (four times
                               // a deform's: a part turned about its bone moves its
                               // silhouette, which the budget counts, not the skeleton)
  int pose_rounds = 4;         // stage 1: detect, add contacts, solve, repeated
  int max_passes = 80;         // stage 2 (at most kMaxResolvePasses)
  int stall_passes = 30;       // stage 2 stops after this many passes without fewer pairs
                               // (0: only at max_passes)
  double step = 0.025;         // stage 2, per pass, in limb radii
  double falloff = 0.8;        // stage 2, radius of a step's spread, in limb radii
  int relax = 8;               // stage 2, relaxation sweeps per pass
  double crease_bend_deg = 30;  // stage 2 first puts the skin carried across the contact
                                // plane of a joint bent more than this onto it; 0: never
  double crease_reach = 2;      // ... within this many limb radii of a new pair's corner
  double crease_softness = 0.3;  // limb radii before the contact plane where the skin
                                 // pressed against it starts to yield
  bool meet = false;            // last, the sides of the contact brought to meet (meet.h)
  double max_damaged_edges = 0.01;  // stage 2 is undone when more than this fraction of the
                                    // limb's edges end over twice or under half their
                                    // skinned length
  SkinOptions skin;            // how stage 1's pose is skinned
  // Where set, how a pose of the rig skins the mesh instead of the rig's own weights: it
  // writes the rig's vertices the pose moves (the resolver's points, its mesh's, are every
  // other vertex's, and the rig's at rest). A chain of a skeleton tree whose vertices
  // other bones share too (a lower leg nested in a leg, whose knee the thigh's bone also
  // moves) is skinned by the tree, so the resolver judges the mesh the session shows.
  std::function<void(const Pose&, std::vector<Eigen::Vector3d>&)> skin_pose;
  std::atomic<int>* progress = nullptr;  // when set, counts the work done (each crease tried,
                                         // each pass of stage 2), for a window to show
};

/// The most a resolve with these options counts in `progress`: the creases tried, and the
/// passes of the surface stage (twice: after a crease, and without one), and all of it again
/// without the pose stage.
int most_progress(const ResolveOptions& options);

struct ResolveReport {
  ContactMeasure before, after;
  bool resolved = false;    // after: no new intersecting face pair
  bool kept_input = false;  // what the stages (or the carrying) made had more pairs than
                            // the input, or as many: undone
  bool nothing_to_resolve = false;  // no new pair before: the stages did not run, and the
                                    // pose and the positions are as they came, bit for bit
  double pose_blend = 0;    // how much of the contact-free pose stage 1 kept (0..1)
  std::vector<ViewFit> fit_before, fit_after;  // per target, oldest first
  double fit_loss_px = 0;                      // largest rise of a view's rms
  double silhouette_moved_px = 0;              // stage 1's pose: the most a part's silhouette
                                               // moved in a target's view (rms, pixels)
  double silhouette_after_px = 0;              // the same of the resolved mesh (the surface's
                                               // moves too), measured, not bounded
  int contacts = 0;                            // stage 1's
  double clearance = 0;                        // stage 1's, for the resolve kept (ring radii)
  double pose_twist = 0;                       // stage 1's fit's twist weight, for the same
  int pose_tries = 0;                          // resolves tried again (another twist weight,
                                               // a wider clearance, no pose stage) where
                                               // pairs were left
  bool pose_dropped = false;                   // the resolve kept is the one without the
                                               // pose stage (it left fewer pairs)
  int passes = 0;                              // stage 2's
  int best_pass = 0;                           // the pass that left the fewest pairs
  bool stalled = false;                        // stopped by stall_passes
  std::vector<int> contact_vertices;           // stage 2's first: the vertices of the new pairs
  int crease_vertices = 0;                     // pressed against a joint's contact plane
  bool crease_rigid = false;                   // with each bone's part carried rigidly
  bool crease_off_the_rest = false;            // the limb pressed off the rest of the mesh
  double crease_softness = 0;                  // the softness it was pressed with, radii
  int limb_edges = 0;                          // edges with a corner on the limb
  int damaged_edges = 0;                       // of them, and of the rest of the mesh's
                                               // edges it moved, those stage 2 made over
                                               // twice or under half their skinned length
  bool surface_undone = false;                 // so many that stage 2 was undone
  int moved_vertices = 0;                      // by stage 2 (its crease and turn-back too),
                                               // or by the carrying
  int unfolded_faces = 0;                      // faces turned over (against the rest face
                                               // turned by its heaviest bone) turned back
  bool pleats_smoothed = false;                // pleats left (the skin folded over itself
                                               // a few rings apart) smoothed out
  int turned_near_contact = 0;                 // faces left turned over within two limb
                                               // radii of the contact
  int carried_together = 0;                    // where every new pair was the rest's own
                                               // crossings carried along (the stages did
                                               // not run): the vertices moved to carry
                                               // them rigidly instead
  MeetReport meet;                             // the sides of the contact brought to meet
  double max_move = 0;                         // by stage 2 (the same), world units
  int turned_over_faces = 0;    // of the resolved skin, and its largest edge stretch over the
  double max_edge_stretch = 0;  // rest and its smallest, measured as a deform's are (by the
  double min_edge_ratio = 1;    // session)
  std::vector<std::pair<std::string, double>> timings_ms;
};

/// What a rig's pose does to the mesh, for measuring and resolving it: built once per rig.
class Resolver {
 public:
  /// `selection` is the one the rig was bound to; `mesh` the rest mesh; its BVHs are built
  /// on `device` (the mesh index's).
  Resolver(const BvhDevice& device, const Mesh& mesh, const selection::Selection& selection,
           const skeleton::Rig& rig);
  ~Resolver();
  Resolver(const Resolver&) = delete;
  Resolver& operator=(const Resolver&) = delete;

  /// Detection at `positions` (every vertex; the pose is what made them).
  ContactMeasure measure(const Pose& pose, const std::vector<Eigen::Vector3d>& positions) const;

  /// The intersecting face pairs at `positions` that the rest mesh lacks, where only the
  /// rig's vertices moved (sorted; the BVH of the rest was built with the resolver).
  std::vector<std::pair<int, int>> new_face_pairs(
      const std::vector<Eigen::Vector3d>& positions) const;

  /// Resolves the intersections of `pose` (fitted to `targets`) and `positions` (its skinned
  /// mesh, every vertex): both are updated.
  ResolveReport resolve(const std::vector<Target>& targets, Pose& pose,
                        std::vector<Eigen::Vector3d>& positions,
                        const ResolveOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sketchbone::deform
