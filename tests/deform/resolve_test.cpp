// Resolving self-intersections (issue 5): the intersection-resolution tests the user named
// — the creature's leg bent into its body, a bent tube folded until it touches itself, a
// finger of hand_closed.obj pushed into its neighbour, and a pose with no contact — each
// through a session, as a person would: select, deform with a target stroke, resolve.
#include "deform/resolve.h"

#include <array>
#include <cmath>
#include <set>

#include "deform/intersections.h"
#include "session/session.h"
#include "support/demo.h"
#include "support/fixtures.h"
#include "support/gltf_check.h"
#include "support/gltf_playback.h"
#include "support/poses.h"

namespace sketchbone::testing {
namespace {

using deform::Pose;
using session::Session;

std::unique_ptr<Session> open(const session::MeshSource& src, const Camera& cam,
                              const std::vector<ScreenStroke>& strokes, int bones,
                              double root_band = skeleton::BindOptions().root_band) {
  auto s = Session::open(src);
  EXPECT_TRUE(s.ok()) << s.error().message;
  auto session = std::move(s).value();
  EXPECT_TRUE(session->set_camera(cam).ok());
  session::SelectRequest req;
  req.strokes = strokes;
  req.bones = bones;
  req.root_band = root_band;
  auto ok = session->select(req);
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  return session;
}

Camera camera(const Vector3d& eye, const Vector3d& target) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.up = Vector3d::UnitY();
  c.fov_y_deg = 40;
  c.width = 1024;
  c.height = 768;
  return c;
}

// What every resolution must show (issue 5): after it the exact test finds no new pair;
// the fit worsens by at most a few pixels; what the surface stage moved lies within two
// limb radii of the contact, and nothing of the rest of the mesh farther away moved at
// all; no triangle flipped. Returns the report.
deform::ResolveReport check_resolution(Session& session, bool contact_expected) {
  const auto rig = session.state().chain()->rig;
  const Pose fitted = session.state().chain()->pose;
  EXPECT_TRUE(session.resolve_intersections().ok());
  const auto& st = session.state();
  EXPECT_TRUE(st.resolve.has_value());
  const deform::ResolveReport r = *st.resolve;
  // What was measured, for the notes.
  std::printf(
      "before: %d new pairs, %d penetrating (depth %.4f), %d folds; after: %d pairs; pose blend "
      "%.3f, fit loss %.3f px; %d passes moved %d vertices by <= %.4f (limb radius %.4f); %.1f "
      "ms; %d of %d limb edges past 2x\n",
      r.before.intersecting_face_pairs, r.before.penetrating_vertices, r.before.max_depth,
      r.before.folds, r.after.intersecting_face_pairs, r.pose_blend, r.fit_loss_px, r.passes,
      r.moved_vertices, r.max_move, rig->radius, r.timings_ms.back().second, r.damaged_edges,
      r.limb_edges);
  const bool found = r.before.intersecting_face_pairs > 0 || r.before.penetrating_vertices > 0 ||
                     r.before.folds > 0;
  EXPECT_EQ(found, contact_expected);
  EXPECT_TRUE(r.resolved);
  EXPECT_EQ(r.after.intersecting_face_pairs, 0);
  EXPECT_LE(r.fit_loss_px, 3.0);
  EXPECT_LE(r.silhouette_moved_px, 3.0);  // (each part's silhouette too, in the target's view)
  EXPECT_TRUE(std::isfinite(r.silhouette_after_px));
  EXPECT_GE(r.clearance, deform::ResolveOptions().clearance);
  // The surface stage against the resolved pose's skinned mesh.
  std::vector<Vector3d> rest, posed;
  for (auto v : session.mesh().vertices()) rest.push_back(position(session.mesh(), v));
  deform::SkinOptions so;
  so.method = st.skinning;
  deform::skin(*rig, st.chain()->pose, rest, posed, so);
  const auto& now = *st.positions;
  std::vector<char> limb(rest.size(), 0);
  for (int v : rig->vertices) limb[v] = 1;
  double farthest = 0;
  for (std::size_t v = 0; v < rest.size(); ++v) {
    if (now[v] == posed[v]) continue;
    double d = 1e300;
    for (int c : r.contact_vertices) d = std::min(d, (posed[c] - posed[v]).norm());
    farthest = std::max(farthest, d);
    if (!limb[v]) {
      EXPECT_LT(d, 2 * rig->radius) << "vertex " << v << " of the rest moved";
    }
  }
  EXPECT_LT(farthest, 2 * rig->radius);
  if (!contact_expected) {  // nothing moves at all
    EXPECT_EQ(r.moved_vertices, 0);
    EXPECT_EQ(r.pose_blend, 0);
    for (std::size_t b = 0; b < fitted.rotations.size(); ++b)
      EXPECT_TRUE(fitted.rotations[b].isApprox(st.chain()->pose.rotations[b], 0)) << b;
  }
  // No flipped triangle: every face keeps its side against the unresolved pose's.
  int flipped = 0;
  for (auto f : session.mesh().faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (auto v : session.mesh().fv_range(f)) c[k++] = v.idx();
    const Vector3d a = (posed[c[1]] - posed[c[0]]).cross(posed[c[2]] - posed[c[0]]);
    const Vector3d b = (now[c[1]] - now[c[0]]).cross(now[c[2]] - now[c[0]]);
    if (a.dot(b) <= 0) ++flipped;
  }
  EXPECT_EQ(flipped, 0);
  return r;
}

// The demo's selection of the creature's front leg (examples/creature_front_leg.json),
// bound without the band behind its root cut unless asked: with the band, the body there
// gives way with the leg and the poses below do not reach into it (TheBandKeeps...).
std::unique_ptr<Session> creature_leg(const Camera& cam, double root_band = 0) {
  return open({"", "creature", 20000}, cam, demo_strokes(), 3, root_band);
}

const Camera kCreatureView = demo_camera();

TEST(IntersectionResolution, TheCreaturesLegBentIntoItsBody) {
  auto session = creature_leg(kCreatureView);
  const auto& rig = *session->state().chain()->rig;
  // Swung back 75° under the belly, the lower bones curled 20° more each: the leg presses
  // into the belly.
  const Pose into_body = bend({-75, -20, -20}, Vector3d::UnitZ());
  ASSERT_TRUE(session->deform(target_of(rig, into_body, kCreatureView)).ok());
  EXPECT_LT(session->state().deform->fit.rms_px, 1);
  const auto r = check_resolution(*session, true);
  EXPECT_GT(r.before.intersecting_face_pairs, 0);
  EXPECT_GT(r.before.penetrating_vertices, 0);
  EXPECT_GT(r.pose_blend, 0);  // the pose gave way
}

// With the band behind the root cut (the default), the same pose swings the body's side
// along with the leg: no new pair, fewer faces turned over (measured 27 -> 9 in this 115°
// bend over three bones), stretch 3.15 -> 1.72.
TEST(IntersectionResolution, TheBandKeepsTheLegSwungUnderTheBellyOutOfIt) {
  std::vector<int> turned;
  for (double band : {0.0, skeleton::BindOptions().root_band}) {
    auto session = creature_leg(kCreatureView, band);
    const auto& rig = *session->state().chain()->rig;
    ASSERT_TRUE(
        session->deform(target_of(rig, bend({-75, -20, -20}, Vector3d::UnitZ()), kCreatureView))
            .ok());
    const auto& d = *session->state().deform;
    const auto pairs = deform::new_pairs(
        deform::intersecting_face_pairs(session->index().device, session->mesh()),
        deform::intersecting_face_pairs(session->index().device, session->mesh(),
                                        *session->state().positions));
    std::printf("root band %.0f: %zu new pairs, %d faces turned over, stretch %.2f\n", band,
                pairs.size(), d.turned_over_faces, d.max_edge_stretch);
    turned.push_back(d.turned_over_faces);
    if (band > 0) {
      EXPECT_EQ(pairs.size(), 0u);
      EXPECT_LT(d.max_edge_stretch, 2.0);
    } else {
      EXPECT_GT(pairs.size(), 0u);
    }
  }
  EXPECT_LT(turned[1], turned[0]);
}

// The creature's leg (band included, as the demo binds it) swung back 80° about its root,
// the knee bent 40° more: the skin turns faces over at the inside of the knee and the leg
// passes into itself. Resolving (the surface's work alone) presses the crease against its
// contact plane and turns those faces back without a new pair: none is left turned over,
// by the deform's own measure. Measured: 58 new pairs and 49 faces turned over, none of
// either after, 29 turned back, 7 ms.
TEST(IntersectionResolution, FacesTheSkinTurnedOverAreTurnedBack) {
  auto session = creature_leg(kCreatureView, skeleton::BindOptions().root_band);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(
      session->deform(target_of(rig, bend({-80, -40, 0}, Vector3d::UnitZ()), kCreatureView)).ok());
  const int turned = session->state().deform->turned_over_faces;
  deform::ResolveOptions options;
  options.pose = false;  // the surface's work alone
  ASSERT_TRUE(session->resolve_intersections(options).ok());
  const auto& r = *session->state().resolve;
  std::printf("leg swung back 80°, knee 40°: %d new pairs, %d faces turned over; after %d pairs, %d "
              "turned over, %d turned back (%s parts), %.1f ms\n",
              r.before.intersecting_face_pairs, turned, r.after.intersecting_face_pairs,
              r.turned_over_faces, r.unfolded_faces, r.crease_rigid ? "rigid" : "skinned",
              r.timings_ms.back().second);
  EXPECT_GT(r.before.intersecting_face_pairs, 0);
  EXPECT_GT(turned, 0);
  EXPECT_GT(r.unfolded_faces, 0);
  EXPECT_EQ(r.after.intersecting_face_pairs, 0);
  EXPECT_EQ(r.turned_over_faces, 0);
  EXPECT_LE(r.damaged_edges, 0.01 * r.limb_edges);
}

// The faces the state keeps as intersecting (what the viewer paints red and the report
// counts) are those of the new pairs the exact test finds over the whole posed mesh, after
// the deform and again after the resolution.
TEST(IntersectionResolution, TheStateKeepsTheFacesOfItsNewPairs) {
  auto session = creature_leg(kCreatureView);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(
      session->deform(target_of(rig, bend({-75, -20, -20}, Vector3d::UnitZ()), kCreatureView))
          .ok());
  const BvhDevice& device = session->index().device;
  const auto input = deform::intersecting_face_pairs(device, session->mesh());
  auto expected_faces = [&] {
    const auto posed = deform::intersecting_face_pairs(device, session->mesh(),
                                                       *session->state().positions);
    std::set<int> faces;
    for (const auto& [f, g] : deform::new_pairs(input, posed)) faces.insert({f, g});
    return std::vector<int>(faces.begin(), faces.end());
  };
  ASSERT_TRUE(session->state().intersecting_faces);
  EXPECT_FALSE(session->state().intersecting_faces->empty());
  EXPECT_EQ(*session->state().intersecting_faces, expected_faces());
  ASSERT_TRUE(session->resolve_intersections().ok());
  ASSERT_TRUE(session->state().intersecting_faces);
  EXPECT_EQ(*session->state().intersecting_faces, expected_faces());
  EXPECT_TRUE(session->state().intersecting_faces->empty());  // resolved
}

// The leg swung back 60° toward the belly crosses no face of the body, but its posed cut
// cylinder, the limb's outline, holds three of the body's vertices: a near contact. With no
// new pair by the exact test there is nothing to resolve, and nothing moves, the pose and
// the surface bit for bit (before, the pose stage ran on the cylinders' word).
TEST(IntersectionResolution, NoNewPairMovesNothingWhateverTheCylindersSay) {
  auto session = creature_leg(kCreatureView);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(
      session->deform(target_of(rig, bend({-60, 0, 0}, Vector3d::UnitZ()), kCreatureView)).ok());
  const Pose pose = session->state().chain()->pose;
  const std::vector<Vector3d> positions = *session->state().positions;
  ASSERT_TRUE(session->resolve_intersections().ok());
  const auto& st = session->state();
  const deform::ResolveReport& r = *st.resolve;
  std::printf("before: %d new pairs, %d penetrating vertices, %d folds\n",
              r.before.intersecting_face_pairs, r.before.penetrating_vertices, r.before.folds);
  EXPECT_EQ(r.before.intersecting_face_pairs, 0);
  EXPECT_GT(r.before.penetrating_vertices, 0);  // what the cylinders say
  EXPECT_TRUE(r.nothing_to_resolve);
  EXPECT_TRUE(r.resolved);
  EXPECT_EQ(r.passes, 0);
  EXPECT_EQ(r.moved_vertices, 0);
  EXPECT_EQ(*st.positions, positions);
  for (std::size_t b = 0; b < pose.rotations.size(); ++b)
    EXPECT_EQ(pose.rotations[b].coeffs(), st.chain()->pose.rotations[b].coeffs()) << b;
}

TEST(IntersectionResolution, APoseWithNoContact) {
  auto session = creature_leg(kCreatureView, skeleton::BindOptions().root_band);
  const auto& rig = *session->state().chain()->rig;
  const Pose forward = bend({30, 10, 10}, Vector3d::UnitZ());  // swung forward, away
  ASSERT_TRUE(session->deform(target_of(rig, forward, kCreatureView)).ok());
  const auto r = check_resolution(*session, false);
  EXPECT_EQ(r.before.intersecting_face_pairs, 0);
  EXPECT_EQ(r.before.penetrating_vertices, 0);
  EXPECT_EQ(r.passes, 0);
}

// The bundled bent tube (r 0.2, a 90° bend) selected from near its base to near its end,
// with six bones, curled 27° more per bone: its end comes round onto its own base.
std::unique_ptr<Session> bent_tube_curled(deform::Skinning skinning) {
  const Camera cam = camera({0.6, 0.8, 4.0}, {0.6, 0.8, 0});
  const auto shape = make_bent_tube(0.2, 0.8, 90, 0.6, {20000});
  auto session = std::move(Session::open({"", "bent_tube", 20000})).value();
  EXPECT_TRUE(session->set_camera(cam).ok());
  const auto index = std::move(index_mesh(session->mesh())).value();
  const auto& axis = *shape.limb("axis");
  session::SelectRequest req;
  req.strokes = {cross_stroke(index, cam, axis, 0.3),
                 cross_stroke(index, cam, axis, axis.length() - 0.15)};
  req.bones = 6;
  EXPECT_TRUE(session->select(req).ok());
  const auto& rig = *session->state().chain()->rig;
  EXPECT_EQ(rig.bones(), 6);
  const Pose curled = bend(std::vector<double>(6, -27), Vector3d::UnitZ());
  EXPECT_TRUE(session->deform(target_of(rig, curled, cam), skinning).ok());
  return session;
}

TEST(IntersectionResolution, ABentTubeFoldedUntilItTouchesItself) {
  auto session = bent_tube_curled(deform::Skinning::kDualQuaternion);
  const auto r = check_resolution(*session, true);
  EXPECT_GT(r.before.intersecting_face_pairs, 0);
  EXPECT_GT(r.passes, 0);  // the surface gave way
}

// The same, skinned linearly: its glTF plays back the resolved mesh exactly, the surface
// stage's moves a morph target that is in at the resolved keyframe only.
// A resolution resolved again: the second finds nothing to do (it moves no vertex) and
// keeps the first one's surface moves; the faces its state keeps as intersecting are
// those of the whole posed mesh's new pairs.
// The surface stage's moves that stretch or shrink more of the limb's edges past twice or
// half their skinned length than allowed are undone, leaving the skinned mesh and the
// contact reported. The bent tube's resolution leaves 60 of its 29,700 limb edges so
// (0.2%, within the default 1%); allowed 0.1%, the surface stays as skinned.
TEST(IntersectionResolution, ASurfaceThatWouldTearTheSkinIsUndone) {
  auto session = bent_tube_curled(deform::Skinning::kDualQuaternion);
  const std::vector<Vector3d> skinned = *session->state().positions;
  deform::ResolveOptions options;
  options.pose = false;
  options.max_damaged_edges = 0.001;
  ASSERT_TRUE(session->resolve_intersections(options).ok());
  const deform::ResolveReport& r = *session->state().resolve;
  EXPECT_TRUE(r.surface_undone);
  EXPECT_GT(r.damaged_edges, 0.001 * r.limb_edges);
  EXPECT_EQ(r.moved_vertices, 0);
  EXPECT_FALSE(r.resolved);
  EXPECT_EQ(r.after.intersecting_face_pairs, r.before.intersecting_face_pairs);
  EXPECT_EQ(*session->state().positions, skinned);
}

// human_man's arm as examples/human_arm_deform.json selects it (two bones, the elbow
// between), the forearm folded 120° onto the upper arm in the view's plane: the inside of
// the elbow passes through itself. Resolving first presses the two sides of the crease
// against the elbow's contact plane, where they meet, with no push (measured: 45 new
// pairs, none after, 20 ms, 6 of 4398 edges past 2x). The pushes alone take passes and
// tear more of the skin: they left 43 pairs after 80 passes until the faces a pass turns
// over were turned back; now 0 after 22 passes, with 21 edges past 2x.
// human_man's arm selected with two bones, and its forearm folded onto the upper arm by
// `degrees` at the elbow.
std::unique_ptr<Session> folded_elbow(const std::string& dir, double degrees) {
  const Camera cam = camera({0.5, 1.45, 1.8}, {0.5, 1.43, 0});
  auto session = open({dir + "/odedstein/human_man.obj", "", 0}, cam,
                      {{{392.8, 355.7}, {391.9, 364.8}, {391.4, 374.9}, {391.3, 385.5},
                        {391.4, 394.6}, {391.8, 401.2}, {392.5, 408.5}, {393.8, 412.7}},
                       {{627.7, 360.4}, {629.5, 367.3}, {629.6, 373.9}, {629.1, 380.5},
                        {627.9, 386.6}, {625.2, 386.9}}},
                      2);
  const auto& rig = *session->state().chain()->rig;
  EXPECT_TRUE(session->deform(target_of(rig, bend({0, -degrees}, Vector3d::UnitZ()), cam)).ok());
  return session;
}

TEST(IntersectionResolution, AFoldedElbowMeetsOnItsContactPlane) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  auto folded = [&](double crease_bend_deg) {
    auto session = folded_elbow(dir, 120);
    deform::ResolveOptions options;
    options.crease_bend_deg = crease_bend_deg;
    EXPECT_TRUE(session->resolve_intersections(options).ok());
    return *session->state().resolve;
  };
  const auto with = folded(deform::ResolveOptions().crease_bend_deg), without = folded(0);
  std::printf("elbow folded 120°: %d new pairs; with the contact plane %d after (%d vertices "
              "pressed against it, %s parts, %d passes), without %d (%d passes); %d and %d of "
              "%d edges past 2x\n",
              with.before.intersecting_face_pairs, with.after.intersecting_face_pairs,
              with.crease_vertices, with.crease_rigid ? "rigid" : "skinned", with.passes,
              without.after.intersecting_face_pairs, without.passes, with.damaged_edges,
              without.damaged_edges, with.limb_edges);
  EXPECT_GT(with.before.intersecting_face_pairs, 0);
  EXPECT_GT(with.crease_vertices, 0);
  EXPECT_EQ(without.crease_vertices, 0);
  EXPECT_EQ(with.after.intersecting_face_pairs, 0);
  EXPECT_EQ(with.passes, 0);
  EXPECT_GT(without.passes, 0);
  EXPECT_LT(with.damaged_edges, without.damaged_edges);
  EXPECT_LE(with.damaged_edges, 0.01 * with.limb_edges);
}

TEST(IntersectionResolution, TheSidesOfAFoldedElbowMeet) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  auto folded = [&](bool meet) {
    auto session = folded_elbow(dir, 120);
    deform::ResolveOptions options;
    options.meet = meet;
    EXPECT_TRUE(session->resolve_intersections(options).ok());
    return std::pair(*session->state().resolve, *session->state().positions);
  };
  const auto [with, at] = folded(true);
  const auto [without, apart] = folded(false);
  std::printf("elbow folded 120°: %d vertices went in, their gap %.3f radii before meeting, "
              "%.3f after (%d rounds, %d refused, %d vertices moved)\n",
              with.meet.vertices, with.meet.gap_before, with.meet.gap_after, with.meet.rounds,
              with.meet.refused, with.meet.moved);
  EXPECT_EQ(without.meet.vertices, 0);  // (off by default: it did not run)
  EXPECT_EQ(without.after.intersecting_face_pairs, 0);
  EXPECT_EQ(with.after.intersecting_face_pairs, 0);
  EXPECT_EQ(with.turned_near_contact, 0);
  EXPECT_LE(with.damaged_edges, 0.01 * with.limb_edges);
  EXPECT_GT(with.meet.vertices, 0);
  EXPECT_GT(with.meet.moved, 0);
  EXPECT_LT(with.meet.gap_after, 0.8 * with.meet.gap_before);
  // Only what went in and the skin around it moved: the same positions elsewhere.
  std::size_t differ = 0;
  for (std::size_t v = 0; v < at.size(); ++v) differ += at[v] != apart[v];
  EXPECT_EQ(differ, static_cast<std::size_t>(with.meet.moved));
}

TEST(IntersectionResolution, AHandCarriedIntoTheWaistIsKeptClearByThePose) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  // Folded 135°, the forearm carries the hand (beyond the selection's tip) into the waist.
  auto session = folded_elbow(dir, 135);
  ASSERT_TRUE(session->resolve_intersections().ok());
  const auto& r = *session->state().resolve;
  std::printf("elbow folded 135°: %d new pairs, %d after (%d contacts, pose blend %.2f, "
              "fit %.2f px lost)\n",
              r.before.intersecting_face_pairs, r.after.intersecting_face_pairs, r.contacts,
              r.pose_blend, r.fit_loss_px);
  // Without the part beyond the tip in the pose stage's cylinder, the pose stage saw no
  // contact and the surface alone left 62 of 126 (the hand cannot be pushed out of the
  // waist without flattening it).
  EXPECT_GT(r.contacts, 0);
  EXPECT_GT(r.pose_blend, 0);
  EXPECT_LE(r.fit_loss_px, deform::ResolveOptions().max_fit_loss_px + 1e-9);
  EXPECT_LE(r.silhouette_moved_px, deform::ResolveOptions().max_fit_loss_px + 1e-9);
  EXPECT_LT(r.after.intersecting_face_pairs, 0.3 * r.before.intersecting_face_pairs);
}

TEST(IntersectionResolution, TheRestsOwnCrossingsAtTheCrotchAreCarriedRigidly) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  // human_man crosses itself at rest at the crotch (68 face pairs), where the right leg's
  // limb meets the band behind its root cut; the thigh raised 125° moves the two sheets by
  // weights that differ there, so their crossings slide onto the next faces: new pairs,
  // every one the rest's own crossings carried along.
  const Camera cam = camera({-2.2, 0.6, 0}, {-0.09, 0.6, 0});
  auto session = open({dir + "/odedstein/human_man.obj", "", 0}, cam,
                      {{{474.84, 284.0}, {498.62, 277.07}, {533.29, 272.42}, {548.19, 271.2},
                        {565.83, 270.52}, {573.44, 270.92}},
                       {{513.82, 599.32}, {501.38, 601.91}, {487.85, 601.87}, {475.11, 597.95},
                        {475.35, 597.56}}},
                      2);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(session->deform(target_of(rig, bend({-125, 0}, Vector3d::UnitX()), cam)).ok());
  const Pose pose = session->state().chain()->pose;
  const std::vector<Vector3d> skinned = *session->state().positions;
  ASSERT_TRUE(session->resolve_intersections().ok());
  const auto& r = *session->state().resolve;
  std::printf("thigh raised 125°: %d new pairs (%d carried from the rest), %d after; %d vertices "
              "carried, %d of %d edges past 2x\n",
              r.before.intersecting_face_pairs, r.before.carried_from_rest,
              r.after.intersecting_face_pairs, r.carried_together, r.damaged_edges, r.limb_edges);
  ASSERT_GT(r.before.intersecting_face_pairs, 0);
  EXPECT_EQ(r.before.carried_from_rest, r.before.intersecting_face_pairs);
  EXPECT_GT(r.carried_together, 0);
  EXPECT_EQ(r.after.intersecting_face_pairs, 0);
  EXPECT_EQ(r.passes, 0);  // neither stage ran
  EXPECT_EQ(r.crease_vertices, 0);
  EXPECT_LE(r.damaged_edges, 0.01 * r.limb_edges);
  // The pose as it came, and only the rig's vertices moved.
  const auto& now = session->state().chain()->pose;
  for (std::size_t b = 0; b < pose.rotations.size(); ++b)
    EXPECT_EQ(now.rotations[b].coeffs(), pose.rotations[b].coeffs()) << b;
  const auto& positions = *session->state().positions;
  std::vector<char> on_rig(positions.size(), 0);
  for (int v : rig.vertices) on_rig[v] = 1;
  for (std::size_t v = 0; v < positions.size(); ++v)
    if (!on_rig[v]) {
      EXPECT_EQ(positions[v], skinned[v]) << v;
    }
  // The whole mesh, by the exact test: no pair the rest lacks.
  const BvhDevice& device = session->index().device;
  EXPECT_TRUE(deform::new_pairs(deform::intersecting_face_pairs(device, session->mesh()),
                                deform::intersecting_face_pairs(device, session->mesh(), positions))
                  .empty());
}

TEST(IntersectionResolution, ResolvingAgainKeepsTheIntersectingFacesTrue) {
  auto session = bent_tube_curled(deform::Skinning::kDualQuaternion);
  ASSERT_TRUE(session->resolve_intersections().ok());
  ASSERT_TRUE(session->resolve_intersections().ok());
  const auto& st = session->state();
  ASSERT_TRUE(st.resolve && st.intersecting_faces && st.positions);
  EXPECT_EQ(st.resolve->moved_vertices, 0);
  const BvhDevice& device = session->index().device;
  const auto fresh =
      deform::new_pairs(deform::intersecting_face_pairs(device, session->mesh()),
                        deform::intersecting_face_pairs(device, session->mesh(), *st.positions));
  std::set<int> faces;
  for (const auto& [f, g] : fresh) faces.insert({f, g});
  EXPECT_EQ(*st.intersecting_faces, std::vector<int>(faces.begin(), faces.end()));
}

TEST(IntersectionResolution, TheSurfaceMovesAreInTheGltf) {
  auto session = bent_tube_curled(deform::Skinning::kLinear);
  ASSERT_TRUE(session->resolve_intersections().ok());
  ASSERT_GT(session->state().resolve->moved_vertices, 0);
  TempDir tmp;
  const std::string path = (tmp.path() / "tube.glb").string();
  ASSERT_TRUE(session->export_gltf(path).ok());
  EXPECT_TRUE(valid_gltf(path));
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  const GltfPlayback play(model);
  const auto keys = session->keyframes();  // the rest, the deform, the resolved deform
  ASSERT_EQ(keys.size(), 3u);
  ASSERT_EQ(play.morph_targets(), 1u);
  // Named, for players to show: the target of keyframe 2.
  const auto& names = model.meshes[0].extras.Get("targetNames");
  ASSERT_TRUE(names.IsArray());
  ASSERT_EQ(names.ArrayLen(), 1u);
  EXPECT_EQ(names.Get(0).Get<std::string>(), "keyframe_2_resolved");
  EXPECT_EQ(play.morph_weight(0, 0), 0);
  EXPECT_EQ(play.morph_weight(1, 0), 0);
  EXPECT_EQ(play.morph_weight(2, 0), 1);
  const auto mesh = session->current_mesh();
  const auto played = play.at(2, true);
  double worst = 0, moved = 0;
  for (auto v : mesh.vertices()) {
    worst = std::max(worst, (played[v.idx()] - position(mesh, v)).norm());
    moved = std::max(moved, keys[2].surface_moves[v.idx()].norm());
  }
  std::printf("glTF playback of the resolved tube: %.2g off, surface moves up to %.2g\n", worst,
              moved);
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(worst, 1e-5);  // float precision, on a mesh about 2 units across
  // Without the morph target, the playback misses the moves.
  double unmorphed = 0;
  const auto skinned_only = play.at(2, true, /*morphs=*/false);
  for (auto v : mesh.vertices())
    unmorphed = std::max(unmorphed, (skinned_only[v.idx()] - position(mesh, v)).norm());
  EXPECT_GT(unmorphed, 0.5 * moved);
}

// hand_closed.obj's middle finger (examples/hand_finger.json) turned 30° toward its
// neighbour, in the palm's plane.
TEST(IntersectionResolution, AFingerOfHandClosedPushedIntoItsNeighbour) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  const Camera cam = camera({0.05, 0.75, 0.9}, {0.03, 0.75, 0.05});
  auto session = open({dir + "/odedstein/hand_closed.obj", "", 0}, cam,
                      {{{436.1, 491.9},
                        {444.3, 496.3},
                        {453.9, 497.9},
                        {461.2, 498.7},
                        {473.5, 499.7},
                        {489.3, 500.7},
                        {502.9, 501.2},
                        {512.2, 501.2},
                        {518.6, 500.8},
                        {526.0, 499.2}},
                       {{472.3, 281.2},
                        {479.3, 278.6},
                        {488.7, 278.6},
                        {498.1, 278.9},
                        {505.8, 279.3},
                        {517.0, 280.2},
                        {524.0, 280.8},
                        {536.4, 282.4},
                        {543.4, 283.7},
                        {546.9, 285.0}}},
                      3);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(session->deform(target_of(rig, bend({-30, 0, 0}, Vector3d::UnitZ()), cam)).ok());
  const auto r = check_resolution(*session, true);
  EXPECT_GT(r.before.intersecting_face_pairs, 0);
  EXPECT_GT(r.passes, 0);
}

// A contact the passes allowed cannot clear is reported, not hidden.
TEST(IntersectionResolution, AnUnresolvedContactIsReported) {
  auto session = creature_leg(kCreatureView);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(
      session->deform(target_of(rig, bend({-75, -20, -20}, Vector3d::UnitZ()), kCreatureView))
          .ok());
  deform::ResolveOptions o;
  o.pose = false;
  o.max_passes = 1;
  ASSERT_TRUE(session->resolve_intersections(o).ok());
  const auto& r = *session->state().resolve;
  EXPECT_FALSE(r.resolved);
  EXPECT_GT(r.after.intersecting_face_pairs, 0);
  EXPECT_EQ(r.passes, 1);
  EXPECT_EQ(r.pose_blend, 0);
}

// Automatically after every deformation: the deformed state is the resolved one, and the
// mesh the session gives is its positions, the rest of the mesh's moved vertices included.
TEST(IntersectionResolution, AutomaticallyAfterEveryDeform) {
  auto session = creature_leg(kCreatureView);
  const auto& rig = *session->state().chain()->rig;
  session->set_auto_resolve(deform::ResolveOptions{});
  ASSERT_TRUE(
      session->deform(target_of(rig, bend({-75, -20, -20}, Vector3d::UnitZ()), kCreatureView))
          .ok());
  const auto& st = session->state();
  ASSERT_TRUE(st.resolve.has_value());
  EXPECT_TRUE(st.resolve->resolved);
  const auto mesh = session->current_mesh();
  for (auto v : mesh.vertices()) ASSERT_EQ(position(mesh, v), (*st.positions)[v.idx()]) << v.idx();
  const BvhDevice& device = session->index().device;
  EXPECT_TRUE(deform::intersecting_face_pairs(device, mesh).size() <=
              deform::intersecting_face_pairs(device, session->mesh()).size());
}

}  // namespace
}  // namespace sketchbone::testing
