#pragma once
// Cutting planes chosen by dynamic programming over candidate tilts (seed §4.5): per
// anchor a set of candidate planes (alpha fixed, beta sampled), each with its cut; a cost
// per candidate and per pair of candidates at neighbouring anchors, each a small separate
// criterion with its own weight (as the OpenMesh decimater's modules); the least-cost path
// through the layered graph in O(k^2 n).

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "selection/anchors.h"
#include "selection/plane_cut.h"

namespace sketchbone::selection {

/// A candidate plane at one anchor with its cut and what the criteria need of it.
struct Candidate {
  double alpha = 0, beta = 0;  // radians (seed §4); ends given from outside have 0, 0
  Plane plane;                 // normal points along the stroke
  FaceHandle anchor_face;      // the cut goes through the anchor in this face
  Eigen::Vector3d anchor_point = Eigen::Vector3d::Zero();
  Cut cut;                               // descriptors always; the polygon only if kept (see
                                         // CandidateOptions::keep_polygons and recut_candidate)
  double natural = 0;                    // signed "natural" rotation about the tilt axis (radians)
  double relative_size = 0;              // (P - P_min) / P_min against the shortest cut P_min
                                         // among its anchor's candidates
  std::vector<Eigen::Vector3d> samples;  // a few evenly spaced points of the cut polygon
};

/// A cost of one candidate on its own (seed §4.1 "natural" criteria).
class UnaryCriterion {
 public:
  virtual ~UnaryCriterion() = default;
  virtual std::string name() const = 0;
  virtual double cost(const Candidate& c) const = 0;
};

/// A cost of two candidates at neighbouring anchors, a before b along the stroke (§4.5).
class PairCriterion {
 public:
  virtual ~PairCriterion() = default;
  virtual std::string name() const = 0;
  virtual double cost(const Candidate& a, const Candidate& b) const = 0;
};

/// The criteria by name, all scale-free (angles in radians, relative differences):
///   unary: "natural"  — |natural rotation| along the cut (length-weighted normals)
///          "size"     — how much longer the cut is than its anchor's shortest (relative)
///   pair:  "angle"    — angle between the plane normals
///          "orthogonality" — angle between the skeleton segment joining the two cut
///                       centres and the planes' mean normal (planes orthogonal to the
///                       skeleton, which is what the selection is made of)
///          "circumference", "area" — relative difference of the cuts'
///          "form_factor" — difference of 4 pi A / P^2
///          "intersection" — fraction of each cut beyond the other's plane (§4.1)
std::unique_ptr<UnaryCriterion> make_unary_criterion(const std::string& name);
std::unique_ptr<PairCriterion> make_pair_criterion(const std::string& name);
std::vector<std::string> criterion_names();

/// Criterion weights by name; a criterion with weight 0 is dropped.
using Weights = std::map<std::string, double>;
Weights default_weights();
/// The largest weight a criterion may have (larger would overflow the costs' sums).
inline constexpr double kMaxWeight = 1e6;
/// Checks names and values (0 to kMaxWeight). @return ok, or Error{invalid_weights}
Status validate_weights(const Weights& weights);

struct CandidateOptions {
  double beta_min_deg = -80;   // lowest tilt candidate (seed §4.5)
  double beta_max_deg = 80;    // highest tilt candidate
  double beta_step_deg = 2;    // candidate spacing: 81 candidates
  double alpha_deg = 90;       // alpha is fixed: perpendicular to the stroke (seed §4.5)
  CutOptions cut;              // limits and region for the candidate cuts
  int samples = 16;            // points per cut kept for the intersection criterion
  bool keep_polygons = false;  // keep every candidate's polygon (memory grows with k n
                               // times the cut length); otherwise only descriptors
};

/// The signed natural rotation of a plane about `axis` (in the plane): the length-weighted
/// mean of the rotations that would make the plane contain each cut segment's normal.
double natural_rotation(const Plane& plane, const Cut& cut, const Eigen::Vector3d& axis);

/// Completes a candidate from its plane and cut (natural rotation, samples).
Candidate make_candidate(const Anchor& anchor, double alpha, double beta, const Plane& plane,
                         Cut cut, int samples = 16);

/// Candidates at one anchor: every beta whose cut exists within the limits, alpha fixed.
std::vector<Candidate> candidates_at(const Mesh& mesh, const Anchor& anchor,
                                     const CandidateOptions& options);

/// Candidates at one anchor over a grid of angles (radians; options' angles unused).
std::vector<Candidate> candidates_over(const Mesh& mesh, const Anchor& anchor,
                                       const std::vector<double>& alphas,
                                       const std::vector<double>& betas,
                                       const CandidateOptions& options);

/// The tilts of options' range in radians.
std::vector<double> candidate_betas(const CandidateOptions& options);

/// Sets every candidate's relative_size against the shortest cut among them.
void set_relative_sizes(std::vector<Candidate>& candidates);

/// Seed §4.5's pruning: keeps the candidates within `reach` steps of a zero of the natural
/// rotation or of a local minimum of circumference or area, in candidate order (all of
/// them when none qualifies).
void prune_candidates(std::vector<Candidate>& candidates, int reach = 1);

/// The candidate's full cut again (the walk is deterministic), for a candidate whose
/// polygon was not kept.
Result<Cut> recut_candidate(const Mesh& mesh, const Candidate& candidate,
                            const CutOptions& options);

struct DpResult {
  std::vector<int> choice;                          // per layer: index of the chosen candidate
  double cost = 0;                                  // total
  std::map<std::string, double> cost_by_criterion;  // weighted, summed along the path
};

/// The least-cost path through the layers (each layer a non-empty list of candidates).
DpResult least_cost_path(const std::vector<std::vector<Candidate>>& layers, const Weights& weights);

/// Alternatives (seed §4.6): for every candidate, the least-cost path through it, in order
/// of cost, each path once; the first is the least-cost path. `accept` sees each path
/// (its choices) and says whether to keep it; the search ends after `max_paths` kept.
std::vector<DpResult> alternative_paths(
    const std::vector<std::vector<Candidate>>& layers, const Weights& weights,
    const std::function<bool(const std::vector<int>& choice)>& accept, int max_paths);

}  // namespace sketchbone::selection
