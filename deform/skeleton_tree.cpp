#include "deform/skeleton_tree.h"

#include <algorithm>
#include <map>

#include "core/parallel.h"
#include "deform/dual_quat.h"

namespace sketchbone::deform {

using Eigen::Vector3d;

int SkeletonTree::bones() const {
  return chains.empty() ? 0 : first_bone.back() + chains.back().rig->bones();
}

BoneRef SkeletonTree::bone_ref(int global) const {
  if (global < 0) return {};
  for (int c = static_cast<int>(chains.size()) - 1; c >= 0; --c)
    if (global >= first_bone[c]) return {c, global - first_bone[c]};
  return {};
}

double SkeletonTree::share_of(int v, int g) const {
  if (offsets[v] == offsets[v + 1]) return g < 0 ? 1.0 : 0.0;
  double w = 0;
  for (const Share* s = begin(v); s != end(v); ++s)
    if (s->bone == g) w += s->weight;
  return w;
}

bool SkeletonTree::descends_from(int c, int ancestor) const {
  for (; c >= 0; c = chains[c].parent.chain)
    if (c == ancestor) return true;
  return false;
}

SkeletonTree empty_tree(std::size_t vertices) {
  SkeletonTree tree;
  tree.offsets.assign(vertices + 1, 0);
  return tree;
}

SkeletonTree add_chain(const SkeletonTree& tree, std::shared_ptr<const skeleton::Rig> rig,
                       BoneRef parent, const Mesh& mesh) {
  const std::size_t n = tree.offsets.size() - 1;
  SkeletonTree out;
  out.chains = tree.chains;
  out.first_bone = tree.first_bone;
  out.first_bone.push_back(tree.bones());
  const int first = out.first_bone.back();
  const int p = tree.global_bone(parent);
  // The new shares of the rig's vertices.
  std::vector<std::vector<Share>> changed(rig->vertices.size());
  std::vector<int> slot(n, -1);
  for (std::size_t k = 0; k < rig->vertices.size(); ++k) {
    const int v = rig->vertices[k];
    const double share = tree.share_of(v, p);
    if (share <= 0) continue;
    slot[v] = static_cast<int>(k);
    std::vector<Share>& s = changed[k];
    if (tree.offsets[v] == tree.offsets[v + 1]) {
      s.push_back({-1, 1.0});
    } else {
      s.assign(tree.begin(v), tree.end(v));
    }
    std::erase_if(s, [&](const Share& x) { return x.bone == p; });
    const auto& inf = rig->influences[k];
    for (int i = 0; i < inf.count; ++i) {
      const int g = inf.bone[i] < 0 ? p : first + inf.bone[i];
      const double w = share * inf.weight[i];
      if (w <= 0) continue;
      auto same = std::find_if(s.begin(), s.end(), [&](const Share& x) { return x.bone == g; });
      if (same != s.end()) {
        same->weight += w;
      } else {
        s.push_back({g, w});
      }
    }
  }
  out.chains.push_back({std::move(rig), parent});
  out.offsets.assign(n + 1, 0);
  out.shares.reserve(tree.shares.size() + 2 * changed.size());
  for (std::size_t v = 0; v < n; ++v) {
    if (slot[v] >= 0) {
      out.shares.insert(out.shares.end(), changed[slot[v]].begin(), changed[slot[v]].end());
    } else {
      out.shares.insert(out.shares.end(), tree.begin(static_cast<int>(v)),
                        tree.end(static_cast<int>(v)));
    }
    out.offsets[v + 1] = static_cast<int>(out.shares.size());
  }
  std::vector<char> moved(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    for (const Share* s = out.begin(static_cast<int>(v)); s != out.end(static_cast<int>(v)); ++s)
      if (s->bone >= 0 && s->weight > 0) moved[v] = 1;
  for (std::size_t v = 0; v < n; ++v)
    if (moved[v]) out.moved.push_back(static_cast<int>(v));
  for (auto f : mesh.faces())
    for (auto c : mesh.fv_range(f))
      if (moved[c.idx()]) {
        out.faces.push_back(f.idx());
        break;
      }
  return out;
}

BoneRef hanging_bone(const SkeletonTree& tree, const skeleton::Rig& rig) {
  // A share of a chain's first bone on the band behind its root cut is that chain reaching
  // into what it hangs from, not a limb of it: there it counts as the share of the bone the
  // chain hangs from (the fixed mesh's for a chain on the rest: the other leg, whose band
  // reaches over the crotch, does not carry a leg selected after it; the hand's for a finger
  // on the posed hand, next to which another finger is selected). The bone carrying v's
  // share g there, or g itself.
  auto carrier = [&](int g, int v) {
    if (g < 0) return g;
    const auto& chain = tree.chains[tree.bone_ref(g).chain];
    const auto& band = chain.rig->band;
    const auto it = std::lower_bound(band.begin(), band.end(), std::pair<int, double>(v, -1.0));
    return it != band.end() && it->first == v ? tree.global_bone(chain.parent) : g;
  };
  std::map<int, double> weight;  // per global bone, -1 the fixed mesh
  std::size_t band = 0;          // rig.band and rig.vertices are both ascending
  for (std::size_t k = 0; k < rig.vertices.size(); ++k) {
    while (band < rig.band.size() && rig.band[band].first < rig.vertices[k]) ++band;
    if (band < rig.band.size() && rig.band[band].first == rig.vertices[k]) continue;  // not the band
    if (rig.arc[k] > rig.radius) continue;
    const int v = rig.vertices[k];
    if (tree.offsets[v] == tree.offsets[v + 1]) {
      weight[-1] += 1;
      continue;
    }
    for (const Share* s = tree.begin(v); s != tree.end(v); ++s)
      weight[carrier(s->bone, v)] += s->weight;
  }
  int best = -1;
  double most = -1;
  for (const auto& [g, w] : weight)
    if (w > most) {
      most = w;
      best = g;
    }
  return tree.bone_ref(best);
}

std::vector<int> moving_with(const SkeletonTree& tree, int c, const std::vector<int>& among) {
  std::vector<char> moves(static_cast<std::size_t>(tree.bones()), 0);
  for (std::size_t d = 0; d < tree.chains.size(); ++d)
    if (tree.descends_from(static_cast<int>(d), c))
      std::fill_n(moves.begin() + tree.first_bone[d], tree.chains[d].rig->bones(), 1);
  std::vector<int> out;
  for (int v : among)
    for (const Share* s = tree.begin(v); s != tree.end(v); ++s)
      if (s->bone >= 0 && moves[s->bone]) {
        out.push_back(v);
        break;
      }
  return out;
}

std::vector<RigidMotion> tree_motions(const SkeletonTree& tree, const std::vector<Pose>& poses) {
  std::vector<RigidMotion> motions(static_cast<std::size_t>(tree.bones()));
  for (std::size_t c = 0; c < tree.chains.size(); ++c) {
    const auto& chain = tree.chains[c];
    const RigidMotion parent = motion_of(tree, motions, chain.parent);
    const auto local = bone_motions(*chain.rig, poses[c]);
    for (std::size_t b = 0; b < local.size(); ++b)
      motions[tree.first_bone[c] + b] = compose(parent, local[b]);
  }
  return motions;
}

RigidMotion motion_of(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
                      BoneRef bone) {
  const int g = tree.global_bone(bone);
  return g < 0 ? RigidMotion{} : motions[g];
}

void skin_tree(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
               const std::vector<Vector3d>& rest, std::vector<Vector3d>& positions,
               const SkinOptions& options) {
  positions = rest;
  skin_vertices(tree, motions, rest, tree.moved, positions, options);
}

void skin_vertices(const SkeletonTree& tree, const std::vector<RigidMotion>& motions,
                   const std::vector<Vector3d>& rest, const std::vector<int>& vertices,
                   std::vector<Vector3d>& positions, const SkinOptions& options) {
  const auto duals = dq::to_duals(motions);
  const bool dqs = options.method == Skinning::kDualQuaternion;
  parallel_for_ranges(
      vertices.size(),
      [&](std::size_t lo, std::size_t hi) {
        for (std::size_t k = lo; k < hi; ++k) {
          const int v = vertices[k];
          const Share* s = tree.begin(v);
          const int n = static_cast<int>(tree.end(v) - s);
          const Vector3d& x = rest[v];
          if (n == 1) {
            positions[v] = s[0].bone < 0 ? x : motions[s[0].bone].apply(x);
          } else if (dqs) {
            positions[v] = dq::blend(
                duals, n, [&](int i) { return s[i].bone; }, [&](int i) { return s[i].weight; }, x);
          } else {
            Vector3d p = Vector3d::Zero();
            for (int i = 0; i < n; ++i)
              p += s[i].weight * (s[i].bone < 0 ? x : motions[s[i].bone].apply(x));
            positions[v] = p;
          }
        }
      },
      options.threads);
}

}  // namespace sketchbone::deform
