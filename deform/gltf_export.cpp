#include "deform/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/input_file.h"

namespace sketchbone::deform {

using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

// One growing buffer; each added array becomes a buffer view and an accessor.
class Builder {
 public:
  explicit Builder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  template <typename T>
  int add(const std::vector<T>& data, int component_type, int type, std::size_t count, int target,
          std::vector<double> min = {}, std::vector<double> max = {}) {
    auto& bytes = model_.buffers[0].data;
    while (bytes.size() % 4) bytes.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bytes.size();
    view.byteLength = data.size() * sizeof(T);
    view.target = target;
    bytes.resize(bytes.size() + view.byteLength);
    std::memcpy(bytes.data() + view.byteOffset, data.data(), view.byteLength);
    model_.bufferViews.push_back(view);
    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_.bufferViews.size()) - 1;
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

 private:
  tinygltf::Model& model_;
};

std::vector<double> as_vector(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Status export_gltf(const Mesh& rest, const skeleton::Rig& rig,
                   const std::vector<Keyframe>& keyframes, Skinning skinning,
                   const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb" && ext != ".gltf")
    return make_error("unsupported_format",
                      "glTF files end in .glb or .gltf, not '" + printable(ext) + "'");
  const int bones = rig.bones();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "sketchbone";
  Builder build(model);

  // The mesh: positions, normals, indices; every vertex bound (the fixed joint is 0).
  const std::size_t n = rest.n_vertices();
  std::vector<float> positions, normals, weights(4 * n, 0.0f);
  std::vector<std::uint16_t> joints(4 * n, 0);
  Vector3d lo = Vector3d::Constant(1e300), hi = -lo;
  for (auto v : rest.vertices()) {
    const Vector3d p = position(rest, v);
    lo = lo.cwiseMin(p.cast<float>().cast<double>());
    hi = hi.cwiseMax(p.cast<float>().cast<double>());
    const auto nn = rest.normal(v);
    for (int k = 0; k < 3; ++k) {
      positions.push_back(static_cast<float>(p[k]));
      normals.push_back(static_cast<float>(nn[k]));
    }
    weights[4 * v.idx()] = 1;
  }
  for (std::size_t k = 0; k < rig.vertices.size(); ++k) {
    const int v = rig.vertices[k];
    const auto& inf = rig.influences[k];
    for (int i = 0; i < 4; ++i) {
      joints[4 * v + i] = static_cast<std::uint16_t>(i < inf.count ? inf.bone[i] + 1 : 0);
      weights[4 * v + i] = i < inf.count ? static_cast<float>(inf.weight[i]) : 0.0f;
    }
  }
  std::vector<std::uint32_t> indices;
  for (auto f : rest.faces())
    for (auto v : rest.fv_range(f)) indices.push_back(static_cast<std::uint32_t>(v.idx()));

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      build.add(positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n,
                TINYGLTF_TARGET_ARRAY_BUFFER, as_vector(lo), as_vector(hi));
  prim.attributes["NORMAL"] = build.add(normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                        n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["JOINTS_0"] = build.add(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                          TINYGLTF_TYPE_VEC4, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["WEIGHTS_0"] = build.add(weights, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                           TINYGLTF_TYPE_VEC4, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.indices = build.add(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                           indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

  // Morph targets: a keyframe's surface moves, in the rest mesh's frame. A player skins a
  // morphed vertex x + d by sum_i w_i M_i, which moves it by (sum_i w_i R_i) d.
  std::vector<std::size_t> morphed;  // the keyframe of each target
  if (bones > 0) {
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      const auto& moves = keyframes[k].surface_moves;
      if (moves.size() != n || std::none_of(moves.begin(), moves.end(), [](const Vector3d& d) {
            return d != Vector3d::Zero();
          }))
        continue;
      std::vector<Eigen::Matrix3d> rotation{Eigen::Matrix3d::Identity()};  // per joint
      for (int b = 0; b < bones; ++b)
        rotation.push_back(keyframes[k].pose.rotations[b].normalized().toRotationMatrix());
      std::vector<float> d(3 * n, 0.0f);
      Vector3d dlo = Vector3d::Zero(), dhi = Vector3d::Zero();
      for (std::size_t v = 0; v < n; ++v) {
        if (moves[v] == Vector3d::Zero()) continue;
        Eigen::Matrix3d blend = Eigen::Matrix3d::Zero();
        for (int i = 0; i < 4; ++i) blend += weights[4 * v + i] * rotation[joints[4 * v + i]];
        const Vector3d back = blend.fullPivLu().solve(moves[v]);
        for (int c = 0; c < 3; ++c) d[3 * v + c] = static_cast<float>(back[c]);
        const Vector3d stored = back.cast<float>().cast<double>();
        dlo = dlo.cwiseMin(stored);
        dhi = dhi.cwiseMax(stored);
      }
      prim.targets.push_back(
          {{"POSITION", build.add(d, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n,
                                  TINYGLTF_TARGET_ARRAY_BUFFER, as_vector(dlo), as_vector(dhi))}});
      morphed.push_back(k);
    }
  }
  tinygltf::Mesh mesh;
  mesh.name = "mesh";
  mesh.primitives.push_back(prim);
  mesh.weights.assign(morphed.size(), 0.0);
  model.meshes.push_back(mesh);

  // Nodes: 0 the mesh, 1 the fixed joint, 2 + b bone b (a chain from the root).
  tinygltf::Node mesh_node;
  mesh_node.name = "mesh";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);
  tinygltf::Node fixed;
  fixed.name = "fixed";
  model.nodes.push_back(fixed);
  for (int b = 0; b < bones; ++b) {
    tinygltf::Node node;
    node.name = "bone" + std::to_string(b);
    const Vector3d t = b == 0 ? rig.joints[0] : Vector3d(rig.joints[b] - rig.joints[b - 1]);
    node.translation = as_vector(t);
    if (b + 1 < bones) node.children.push_back(3 + b);
    model.nodes.push_back(node);
  }
  tinygltf::Skin skin;
  skin.name = "limb";
  skin.joints.push_back(1);
  for (int b = 0; b < bones; ++b) skin.joints.push_back(2 + b);
  std::vector<float> ibm;
  for (int j = 0; j <= bones; ++j) {
    const Vector3d t = j == 0 ? Vector3d::Zero() : Vector3d(-rig.joints[j - 1]);
    const float m[16] = {1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         static_cast<float>(t.x()),
                         static_cast<float>(t.y()),
                         static_cast<float>(t.z()),
                         1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  skin.inverseBindMatrices = build.add(ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4,
                                       static_cast<std::size_t>(bones + 1), 0);
  model.skins.push_back(skin);
  tinygltf::Scene scene;
  scene.nodes = {0, 1};
  if (bones > 0) scene.nodes.push_back(2);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // The animation: a keyframe per pose at its time; each bone's local rotation.
  if (!keyframes.empty() && bones > 0) {
    std::vector<float> times;
    for (const Keyframe& key : keyframes) times.push_back(static_cast<float>(key.time));
    const int input = build.add(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR,
                                times.size(), 0, {static_cast<double>(times.front())},
                                {static_cast<double>(times.back())});
    tinygltf::Animation anim;
    anim.name = "session";
    // A node's property, keyed linearly at every keyframe by the accessor's values.
    auto animate = [&](int node, const char* property, int output) {
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = output;
      sampler.interpolation = "LINEAR";
      anim.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(anim.samplers.size()) - 1;
      channel.target_node = node;
      channel.target_path = property;
      anim.channels.push_back(channel);
    };
    for (int b = 0; b < bones; ++b) {
      std::vector<float> rot;
      for (const Keyframe& key : keyframes) {
        const Pose& p = key.pose;
        const Quaterniond q = b == 0
                                  ? p.rotations[0].normalized()
                                  : (p.rotations[b - 1].conjugate() * p.rotations[b]).normalized();
        rot.insert(rot.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()),
                               static_cast<float>(q.z()), static_cast<float>(q.w())});
      }
      animate(
          2 + b, "rotation",
          build.add(rot, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, keyframes.size(), 0));
    }
    if (!morphed.empty()) {  // each target in at its keyframe, out at the others
      std::vector<float> w;
      for (std::size_t k = 0; k < keyframes.size(); ++k)
        for (std::size_t t : morphed) w.push_back(t == k ? 1.0f : 0.0f);
      animate(0, "weights",
              build.add(w, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, w.size(), 0));
    }
    model.animations.push_back(anim);
  }
  tinygltf::Value::Object info;
  info["skinning"] =
      tinygltf::Value(std::string(skinning == Skinning::kLinear ? "linear" : "dual_quaternion"));
  tinygltf::Value::Object extras;
  extras["sketchbone"] = tinygltf::Value(info);
  model.asset.extras = tinygltf::Value(extras);

  const bool binary = ext == ".glb";
  return write_atomically(path, [&](const std::string& tmp) {
    tinygltf::TinyGLTF writer;
    return writer.WriteGltfSceneToFile(&model, tmp, true, true, !binary, binary);
  });
}

}  // namespace sketchbone::deform
