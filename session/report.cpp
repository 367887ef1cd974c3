#include "session/report.h"

#include "core/input_file.h"
#include "selection/one_stroke.h"
#include "selection/quality.h"

namespace sketchbone::session {

using nlohmann::json;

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
  j["mode"] = selection::mode_name(sel.mode);
  j["method"] = selection::method_name(sel.method);
  if (sel.end_planes) j["end_planes"] = selection::end_plane_method_name(*sel.end_planes);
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
  const auto& q = sel.quality;
  j["quality"] = {{"far_vertices", q.far_vertices},
                  {"far_fraction", q.far_fraction},
                  {"roi_area_ratio", q.roi_area_ratio},
                  {"skeleton_outside", q.skeleton_outside},
                  {"max_cut_ratio", q.max_cut_ratio},
                  {"max_turn_deg", q.max_turn_deg},
                  {"end_obliqueness", {q.end_obliqueness[0], q.end_obliqueness[1]}}};
  j["warnings"] = selection::all_warnings(sel);
  j["notes"] = sel.notes;
  j["timings_ms"] = timings_json(sel.timings_ms);
  return j;
}

json parent_json(const deform::BoneRef& parent) {
  if (parent.chain < 0) return nullptr;
  return {{"chain", parent.chain}, {"bone", parent.bone}};
}

json contact_json(const deform::ContactMeasure& m) {
  return {{"intersecting_face_pairs", m.intersecting_face_pairs},
          {"penetrating_vertices", m.penetrating_vertices},
          {"max_depth", m.max_depth},
          {"folds", m.folds},
          {"carried_from_rest", m.carried_from_rest}};
}

json resolve_json(const deform::ResolveReport& r) {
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
          {"nothing_to_resolve", r.nothing_to_resolve},
          {"carried_together", r.carried_together},
          {"pose_blend", r.pose_blend},
          {"contacts", r.contacts},
          {"clearance", r.clearance},
          {"pose_twist", r.pose_twist},
          {"pose_tries", r.pose_tries},
          {"pose_dropped", r.pose_dropped},
          {"fit_loss_px", r.fit_loss_px},
          {"silhouette_moved_px", r.silhouette_moved_px},
          {"silhouette_after_px", r.silhouette_after_px},
          {"views", views},
          {"passes", r.passes},
          {"best_pass", r.best_pass},
          {"stalled", r.stalled},
          {"moved_vertices", r.moved_vertices},
          {"crease_vertices", r.crease_vertices},
          {"crease_parts", r.crease_vertices == 0 ? "none" : r.crease_rigid ? "rigid" : "skinned"},
          {"crease_off_the_rest", r.crease_off_the_rest},
          {"pleats_smoothed", r.pleats_smoothed},
          {"meet", {{"vertices", r.meet.vertices},
                    {"moved", r.meet.moved},
                    {"rounds", r.meet.rounds},
                    {"refused", r.meet.refused},
                    {"gap_before", r.meet.gap_before},
                    {"gap_after", r.meet.gap_after}}},
          {"crease_softness", r.crease_softness},
          {"limb_edges", r.limb_edges},
          {"damaged_edges", r.damaged_edges},
          {"surface_undone", r.surface_undone},
          {"max_move", r.max_move},
          {"unfolded_faces", r.unfolded_faces},
          {"turned_near_contact", r.turned_near_contact},
          {"turned_over_faces", r.turned_over_faces},
          {"max_edge_stretch", r.max_edge_stretch},
          {"min_edge_ratio", r.min_edge_ratio},
          {"timings_ms", timings_json(r.timings_ms)}};
}

// Messages quote what they were given (paths, a parser's view of the bytes): written
// printable, so that bytes that are not UTF-8 stay readable in the report.
json error_json(const Error& e) { return {{"code", e.code}, {"message", printable(e.message)}}; }

json deform_json(const Session& session, const SessionState& st) {
  json report;
  const deform::FitReport& fit = st.deform->fit;
  report["fit"] = {{"rms_px", fit.rms_px},
                   {"max_px", fit.max_px},
                   {"iterations", fit.iterations},
                   {"converged", fit.converged}};
  report["chain"] = st.deform->chain;
  report["joints"] = to_json(session.chain_joints(st, st.current));
  report["bone_length_change"] = fit.bone_length_change;
  // Added fields: the skin's health where the pose moved it.
  report["turned_over_faces"] = st.deform->turned_over_faces;
  report["max_edge_stretch"] = st.deform->max_edge_stretch;
  report["min_edge_ratio"] = st.deform->min_edge_ratio;
  report["warnings"] = st.deform->warnings;
  json views = json::array();
  for (const auto& v : fit.views)
    views.push_back({{"rms_px", v.rms_px}, {"max_px", v.max_px}, {"rms_px_before", v.rms_px_before}});
  report["views"] = views;
  // Added field: the earlier view that gave way to this target, when one did.
  if (fit.gave_way >= 0)
    report["gave_way"] = {{"view", fit.gave_way}, {"px", fit.gave_way_px}};
  report["fit"]["balance_rounds"] = fit.balance_rounds;
  report["timings_ms"] = timings_json(st.deform->timings_ms);
  report["skinning"] = st.skinning == Skinning::kLinear ? "linear" : "dual_quaternion";
  // Faces of self-intersections the pose (and the resolution, when it ran) left that the
  // input mesh did not have.
  report["intersecting_faces"] = st.intersecting_faces ? st.intersecting_faces->size() : 0;
  if (st.resolve) report["intersections"] = resolve_json(*st.resolve);
  return report;
}

}  // namespace sketchbone::session
