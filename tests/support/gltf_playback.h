#pragma once
// Plays a glTF file that sketchbone exported back as a glTF player would, independently of
// the exporter: joint matrices from the node tree and the animation's rotations and translations, the
// inverse bind matrices, the joints and weights of each vertex (every set), the morph targets weighted
// as the animation says; blended linearly (as players do) or by dual quaternions (as
// sketchbone skins unless asked for linear).

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

namespace sketchbone::testing {

class GltfPlayback {
 public:
  explicit GltfPlayback(const tinygltf::Model& model) : model_(model) {
    const auto& prim = model.meshes.at(0).primitives.at(0);
    rest_ = floats(prim.attributes.at("POSITION"));
    // Each vertex's joints and weights: four a set, JOINTS_0 and WEIGHTS_0, then _1, ...
    influences_.resize(rest_.size() / 3);
    for (int set = 0; prim.attributes.count("JOINTS_" + std::to_string(set)); ++set) {
      const auto w = floats(prim.attributes.at("WEIGHTS_" + std::to_string(set)));
      const auto& ja = model.accessors[prim.attributes.at("JOINTS_" + std::to_string(set))];
      const auto& jv = model.bufferViews[ja.bufferView];
      const auto* j = reinterpret_cast<const std::uint16_t*>(model.buffers[jv.buffer].data.data() +
                                                             jv.byteOffset + ja.byteOffset);
      for (std::size_t v = 0; v < influences_.size(); ++v)
        for (int i = 0; i < 4; ++i)
          if (w[4 * v + i] != 0) influences_[v].push_back({j[4 * v + i], w[4 * v + i]});
    }
    for (const auto& target : prim.targets) morphs_.push_back(floats(target.at("POSITION")));
    for (const auto& ch : model.animations.empty() ? std::vector<tinygltf::AnimationChannel>{}
                                                   : model.animations[0].channels)
      if (ch.target_path == "weights" && ch.target_node == 0)
        morph_weights_ = floats(model.animations[0].samplers[ch.sampler].output);
  }

  std::size_t vertices() const { return rest_.size() / 3; }
  /// The animation's keyframe times, seconds (its first sampler's input).
  std::vector<float> times() const {
    if (model_.animations.empty()) return {};
    return floats(model_.animations[0].samplers.at(0).input);
  }
  std::size_t morph_targets() const { return morphs_.size(); }
  Eigen::Vector3d rest(std::size_t v) const {
    return {rest_[3 * v], rest_[3 * v + 1], rest_[3 * v + 2]};
  }
  /// Morph target t's weight at keyframe k.
  double morph_weight(int k, std::size_t t) const {
    return morph_weights_.at(k * morphs_.size() + t);
  }

  /// The mesh at keyframe k (with its morph targets, unless `morphs` is false).
  std::vector<Eigen::Vector3d> at(int k, bool linear, bool morphs = true) const {
    const auto m = joint_matrices(k);
    std::vector<Eigen::Vector3d> out;
    for (std::size_t v = 0; v < vertices(); ++v) {
      Eigen::Vector3d x = rest(v);
      for (std::size_t t = 0; morphs && t < morphs_.size(); ++t)
        x += morph_weight(k, t) *
             Eigen::Vector3d(morphs_[t][3 * v], morphs_[t][3 * v + 1], morphs_[t][3 * v + 2]);
      out.push_back(linear ? lbs(m, influences_[v], x) : dqs(m, influences_[v], x));
    }
    return out;
  }

 private:
  std::vector<float> floats(int accessor) const {
    const auto& a = model_.accessors[accessor];
    const auto& v = model_.bufferViews[a.bufferView];
    const float* p = reinterpret_cast<const float*>(model_.buffers[v.buffer].data.data() +
                                                    v.byteOffset + a.byteOffset);
    return std::vector<float>(p, p + v.byteLength / sizeof(float));
  }

  // Each skin joint's global transform at keyframe k times its inverse bind matrix.
  std::vector<Eigen::Isometry3d> joint_matrices(int k) const {
    const auto& nodes = model_.nodes;
    std::vector<Eigen::Isometry3d> local(nodes.size(), Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].translation.size() == 3)
        local[i].translation() = Eigen::Vector3d(nodes[i].translation[0], nodes[i].translation[1],
                                                 nodes[i].translation[2]);
    for (const auto& ch : model_.animations[0].channels) {
      const auto out = floats(model_.animations[0].samplers[ch.sampler].output);
      if (ch.target_path == "rotation") {
        const Eigen::Quaterniond q(out[4 * k + 3], out[4 * k], out[4 * k + 1], out[4 * k + 2]);
        local[ch.target_node].linear() = q.normalized().toRotationMatrix();
      } else if (ch.target_path == "translation") {
        local[ch.target_node].translation() =
            Eigen::Vector3d(out[3 * k], out[3 * k + 1], out[3 * k + 2]);
      }
    }
    std::vector<Eigen::Isometry3d> global(nodes.size(), Eigen::Isometry3d::Identity());
    std::function<void(int, const Eigen::Isometry3d&)> walk = [&](int i,
                                                                  const Eigen::Isometry3d& parent) {
      global[i] = parent * local[i];
      for (int c : nodes[i].children) walk(c, global[i]);
    };
    for (int root : model_.scenes[0].nodes) walk(root, Eigen::Isometry3d::Identity());
    const auto& skin = model_.skins[0];
    const auto ibm = floats(skin.inverseBindMatrices);
    std::vector<Eigen::Isometry3d> m;
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
      Eigen::Matrix4d inv;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) inv(r, c) = ibm[16 * j + 4 * c + r];  // column-major
      m.push_back(global[skin.joints[j]] * Eigen::Isometry3d(inv));
    }
    return m;
  }

  struct Influence {
    std::uint16_t joint;
    float weight;
  };

  static Eigen::Vector3d lbs(const std::vector<Eigen::Isometry3d>& m,
                             const std::vector<Influence>& inf, const Eigen::Vector3d& x) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& [j, w] : inf) p += w * (m[j] * x);
    return p;
  }

  static Eigen::Vector3d dqs(const std::vector<Eigen::Isometry3d>& m,
                             const std::vector<Influence>& inf, const Eigen::Vector3d& x) {
    const Eigen::Quaterniond pivot(m[inf.at(0).joint].rotation());
    Eigen::Vector4d real = Eigen::Vector4d::Zero(), dual = Eigen::Vector4d::Zero();
    for (const auto& [j, w] : inf) {
      const Eigen::Quaterniond q(m[j].rotation());
      const Eigen::Vector3d t = m[j].translation();
      const Eigen::Quaterniond d = Eigen::Quaterniond(0, t.x(), t.y(), t.z()) * q;
      const double sign = q.coeffs().dot(pivot.coeffs()) < 0 ? -1 : 1;
      real += sign * w * q.coeffs();
      dual += sign * w * 0.5 * d.coeffs();
    }
    const double norm = real.norm();
    const Eigen::Quaterniond r(Eigen::Vector4d(real / norm)), dq(Eigen::Vector4d(dual / norm));
    return Eigen::Vector3d(r * x + 2 * (dq * r.conjugate()).vec());
  }

  const tinygltf::Model& model_;
  std::vector<float> rest_;
  std::vector<std::vector<Influence>> influences_;
  std::vector<std::vector<float>> morphs_;
  std::vector<float> morph_weights_;
};

}  // namespace sketchbone::testing
