// The table the seed never had: every one-stroke optimiser on procedural shapes with known
// axes, with strokes drawn as a person would (along the visible side of the axis, a pixel
// of jitter, past the silhouette where the limb ends in a tip). For each method and shape:
// skeleton error (median, max, relative to the radius), plane-normal error (degrees), ROI
// correctness (precision / recall against the true limb between the end cuts) and time.
//
//   method_table [--scale F] [--check] [--only NAME]
//
// --check exits 1 unless dynamic programming with the default weights, both the seed's (alpha
// fixed) and the default (alpha and beta alternating), meets the goals on every shape (skeleton
// median <= 5% of the radius, normals <= 5° median, the star's clusters); ctest runs it so on small
// meshes.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "selection/one_stroke.h"
#include "support/limb_strokes.h"

namespace {

using namespace sketchbone;
using Eigen::Vector3d;

Camera look_at(const Vector3d& target, const Vector3d& from, double distance) {
  Camera c;
  c.target = target;
  c.eye = target + distance * from.normalized();
  c.up = Vector3d::UnitY();
  return c;
}

// The shape turned about the origin, its limbs with it.
Shape turned(Shape s, const Eigen::Matrix3d& r) {
  for (auto v : s.mesh.vertices()) s.mesh.set_point(v, to_point(r * position(s.mesh, v)));
  update_normals(s.mesh);
  for (auto& limb : s.limbs)
    for (auto& p : limb.axis) p = r * p;
  return s;
}

struct Case {
  std::string name;
  std::string shape;               // key into the shape cache
  std::vector<std::string> limbs;  // one, or two for a stroke spanning two prongs
  testing::AlongStroke stroke;
  Vector3d view_from;
  double distance = 3.5;
  // Expectations of --check beyond the common goals.
  std::vector<std::string> planes_across = {};  // every plane lies across one of these limbs
  std::vector<std::string> also_between = {};   // limbs that hang between the end cuts and so
                                                // belong to the ROI too (the star's third prong)
  bool tip = false;                             // the limbs end in rounded tips
};

struct Row {
  bool ok = false;
  std::string error;
  double skel_median = 0, skel_max = 0, normal_median = 0, normal_max = 0;
  double precision = 0, recall = 0, ms = 0;
  int interpretations = 0;
  std::map<std::string, int> planes_per_limb;  // planes across each limb (within 10°)
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double line_angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 /
         std::numbers::pi;
}

Row measure(const Shape& shape, const MeshIndex& index, const std::vector<Limb>& limbs,
            const std::vector<Limb>& between, const selection::Selection& sel) {
  Row row;
  row.ok = true;
  std::vector<double> skel, normal;
  auto nearest = [&](const Vector3d& p, double* s, double* d) {
    int best = 0;
    *d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < limbs.size(); ++i) {
      double si = 0;
      const double di = limbs[i].distance_to_axis(p, &si) / limbs[i].radius_at(si);
      if (di < *d) {
        *d = di;
        *s = si;
        best = static_cast<int>(i);
      }
    }
    return best;
  };
  std::vector<std::pair<int, double>> where;  // per skeleton point: limb, arc length
  for (std::size_t i = 0; i < sel.skeleton.size(); ++i) {
    double s = 0, d = 0;
    const int l = nearest(sel.skeleton[i], &s, &d);
    skel.push_back(d);
    const double a = line_angle_deg(sel.planes[i].normal, limbs[l].tangent_at(s));
    normal.push_back(a);
    if (a < 10) ++row.planes_per_limb[limbs[l].name];
    where.emplace_back(l, s);
  }
  row.skel_median = median(skel);
  row.skel_max = *std::max_element(skel.begin(), skel.end());
  row.normal_median = median(normal);
  row.normal_max = *std::max_element(normal.begin(), normal.end());
  // ROI against the truth: the limb's vertices (within 1.3 radii of its axis) between the
  // arc lengths of the first and the last cut centre, one mean edge of slack at each end.
  const double band = 1.5 * index.mean_edge;
  std::size_t in_roi = 0, in_roi_true = 0, truth = 0, truth_found = 0;
  for (auto v : shape.mesh.vertices()) {
    const Vector3d p = position(shape.mesh, v);
    bool on = false, inside = false;
    for (std::size_t l = 0; l < limbs.size(); ++l) {
      double s = 0;
      const double d = limbs[l].distance_to_axis(p, &s);
      if (d > 1.3 * limbs[l].radius_at(s) + band) continue;
      // The arc range this limb's skeleton points cover.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const auto& [wl, ws] : where) {
        if (wl != static_cast<int>(l)) continue;
        lo = std::min(lo, ws);
        hi = std::max(hi, ws);
      }
      if (s >= lo - band && s <= hi + band) on = true;
      if (s > lo + 4 * band && s < hi - 4 * band) inside = true;
    }
    for (const Limb& limb : between) {
      double s = 0;
      if (limb.distance_to_axis(p, &s) < 1.3 * limb.radius_at(s) + band) on = true;
    }
    const bool in = sel.roi.vertex_in[v.idx()];
    in_roi += in;
    in_roi_true += in && on;
    truth += inside;
    truth_found += inside && in;
  }
  row.precision = in_roi ? static_cast<double>(in_roi_true) / in_roi : 0;
  row.recall = truth ? static_cast<double>(truth_found) / truth : 1;
  for (const auto& [stage, ms] : sel.timings_ms) row.ms += ms;
  row.interpretations = sel.interpretations;
  return row;
}

struct Method {
  std::string name;
  std::function<void(selection::OneStrokeOptions&)> set;
  bool goals = false;  // --check holds it to the goals
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"every one-stroke optimiser on shapes with known axes"};
  double scale = 1;
  bool check = false;
  std::string only;
  app.add_option("--scale", scale, "face counts times this (0.25 for a quick run)");
  app.add_flag("--check", check, "exit 1 unless dp meets the goals on every shape");
  app.add_option("--only", only, "run only the cases whose name contains this");
  CLI11_PARSE(app, argc, argv);

  auto faces = [&](int n) { return ShapeOptions{std::max(500, int(n * scale))}; };
  std::map<std::string, std::function<Shape()>> makers = {
      {"cylinder", [&] { return make_cylinder(0.25, 2, faces(20000)); }},
      {"tilted_cylinder",
       [&] {
         const Eigen::Matrix3d r =
             (Eigen::AngleAxisd(0.6, Vector3d::UnitX()) * Eigen::AngleAxisd(0.4, Vector3d::UnitZ()))
                 .toRotationMatrix();
         return turned(make_cylinder(0.25, 2, faces(20000)), r);
       }},
      {"cone", [&] { return make_cone(0.5, 1.5, faces(30000)); }},
      {"bump_cylinder", [&] { return make_bump_cylinder(0.25, 2, 0.12, faces(30000)); }},
      {"bent_tube", [&] { return make_bent_tube(0.2, 0.8, 90, 0.6, faces(30000)); }},
      {"star", [&] { return make_star(faces(40000)); }},
      {"creature", [&] { return make_creature(faces(40000)); }},
  };
  auto along = [](double from, double to, double past = 0, unsigned seed = 1) {
    testing::AlongStroke s;
    s.from = from;
    s.to = to;
    s.past_end_px = past;
    s.seed = seed;
    return s;
  };
  const std::vector<Case> cases = {
      {"cylinder", "cylinder", {"axis"}, along(0.3, 1.7), {0.3, 0.2, 1}},
      {"tilted_cylinder", "tilted_cylinder", {"axis"}, along(0.3, 1.7, 0, 2), {0.2, 0.3, 1}},
      {"cone_toward_apex", "cone", {"axis"}, along(0.15, 1.1, 0, 3), {0.1, 0.2, 1}},
      {"cone_away_from_apex", "cone", {"axis"}, along(1.1, 0.15, 0, 4), {0.1, 0.2, 1}},
      {"bump_under_stroke", "bump_cylinder", {"axis"}, along(0.3, 1.7, 0, 5), {0.15, 0.1, 1}},
      {"bent_tube", "bent_tube", {"axis"}, along(0.2, 2.25, 0, 6), {0, 0, 1}, 4},
      {"star_one_prong",
       "star",
       {"prong0"},
       along(0.45, 1.6, 12, 7),
       {0.2, 0.1, 1},
       4,
       {"prong0"},
       {},
       true},
      {"star_two_prongs",
       "star",
       {"prong1", "prong0"},
       along(0.35, 2.85, 12, 8),
       {0.1, 0.1, 1},
       4.5,
       {"prong1", "prong0"},
       {"prong2"},
       true},
      {"creature_front_leg",
       "creature",
       {"front_left_leg"},
       along(0.25, 0.82, 12, 9),
       {0.3, 0.15, 1},
       3.5,
       {},
       {},
       true},
      {"creature_hind_leg",
       "creature",
       {"hind_right_leg"},
       along(0.25, 0.82, 12, 10),
       {-0.3, 0.1, -1},
       3.5,
       {},
       {},
       true},
      {"creature_tail",
       "creature",
       {"tail"},
       along(0.33, 0.9, 12, 11),
       {0.1, 0.5, 1},
       3.5,
       {},
       {},
       true},
  };
  const std::vector<Method> methods = {
      {"normals", [](auto& o) { o.method = selection::OneStrokeMethod::kNormals; }},
      {"local", [](auto& o) { o.method = selection::OneStrokeMethod::kLocal; }},
      {"sweep", [](auto& o) { o.method = selection::OneStrokeMethod::kSweep; }},
      {"cluster", [](auto& o) { o.method = selection::OneStrokeMethod::kCluster; }},
      {"dp, α fixed (the seed's)", [](auto& o) { o.joint = selection::JointAlphaBeta::kNone; },
       true},
      {"dp, α fixed, pruned",
       [](auto& o) {
         o.joint = selection::JointAlphaBeta::kNone;
         o.prune = true;
       }},
      {"dp (α, β alternating, the default)", [](auto&) {}, true},
      {"dp, (α, β) grid", [](auto& o) { o.joint = selection::JointAlphaBeta::kGrid; }},
  };

  std::printf(
      "| shape | method | skeleton median / max (× r) | normal median / max (°) | "
      "ROI precision / recall | interp. | ms |\n|---|---|---|---|---|---|---|\n");
  std::map<std::string, Shape> shapes;
  std::map<std::string, MeshIndex> indices;
  int failures = 0;
  for (const Case& c : cases) {
    if (!only.empty() && c.name.find(only) == std::string::npos) continue;
    if (!shapes.count(c.shape)) {
      shapes.emplace(c.shape, makers.at(c.shape)());
      auto index = index_mesh(shapes.at(c.shape).mesh);
      if (!index.ok()) {
        std::fprintf(stderr, "%s: %s\n", c.shape.c_str(), index.error().message.c_str());
        return 2;
      }
      indices.emplace(c.shape, std::move(index).value());
    }
    const Shape& shape = shapes.at(c.shape);
    const MeshIndex& index = indices.at(c.shape);
    std::vector<Limb> limbs, between;
    for (const auto& name : c.limbs)
      limbs.push_back(c.tip ? testing::to_tip(*shape.limb(name)) : *shape.limb(name));
    for (const auto& name : c.also_between) between.push_back(*shape.limb(name));
    const Limb drawn = limbs.size() == 2 ? testing::joined_limbs(limbs[0], limbs[1]) : limbs[0];
    const double mid = 0.5 * (c.stroke.from + c.stroke.to);
    const Camera cam = look_at(drawn.point_at(mid), c.view_from, c.distance);
    const auto stroke = testing::along_stroke(cam, drawn, c.stroke);
    for (const Method& m : methods) {
      selection::OneStrokeOptions options;
      m.set(options);
      auto sel = selection::select_one_stroke(index, cam, stroke, options);
      Row row;
      if (sel.ok()) {
        row = measure(shape, index, limbs, between, *sel);
      } else {
        row.error = sel.error().code;
      }
      if (!row.ok) {
        std::printf("| %s | %s | fails: `%s` | | | | |\n", c.name.c_str(), m.name.c_str(),
                    row.error.c_str());
      } else {
        std::printf("| %s | %s | %.1f%% / %.0f%% | %.1f / %.0f | %.0f%% / %.0f%% | %d | %.0f |\n",
                    c.name.c_str(), m.name.c_str(), 100 * row.skel_median, 100 * row.skel_max,
                    row.normal_median, row.normal_max, 100 * row.precision, 100 * row.recall,
                    row.interpretations, row.ms);
      }
      std::fflush(stdout);
      if (!check || !m.goals) continue;
      std::vector<std::string> why;
      if (!row.ok) why.push_back("fails: " + row.error);
      if (row.ok && row.skel_median > 0.05) why.push_back("skeleton median above 5%");
      if (row.ok && row.normal_median > 5) why.push_back("normal median above 5°");
      if (row.ok && row.precision < 0.95) why.push_back("ROI precision below 95%");
      if (row.ok && row.recall < 0.9) why.push_back("ROI recall below 90%");
      // Clusters: at least a quarter of the planes across each named limb, and nearly all
      // planes across one of them.
      if (row.ok && !c.planes_across.empty()) {
        int across = 0;
        for (const auto& l : c.planes_across) {
          const int k = row.planes_per_limb[l];
          across += k;
          if (4 * k * c.planes_across.size() < sel->planes.size())
            why.push_back("too few planes across " + l);
        }
        if (across < 0.9 * sel->planes.size()) why.push_back("planes not across the prongs");
      }
      for (const auto& w : why) {
        std::fprintf(stderr, "goal missed: %s, %s: %s\n", c.name.c_str(), m.name.c_str(),
                     w.c_str());
        ++failures;
      }
    }
  }
  std::printf("\nDefault weights:");
  for (const auto& [name, w] : selection::default_weights())
    std::printf(" %s %.2g", name.c_str(), w);
  std::printf("\n");
  return failures ? 1 : 0;
}
