// libFuzzer target: a mesh reader (the format is this build's SKETCHBONE_FUZZ_FORMAT) and
// the mesh built from what it read. A finding is a crash, a sanitizer report, a leak, a
// run past the time or memory limit, or a loaded mesh that breaks what loading promises.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sketchbone;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto loaded = load_mesh_from_bytes(bytes, MeshFormat::SKETCHBONE_FUZZ_FORMAT);
  if (!loaded.ok()) {
    if (loaded.error().code.empty() || loaded.error().message.empty()) __builtin_trap();
    return 0;
  }
  const Mesh& mesh = loaded->mesh;
  // A loaded mesh has faces, finite points of a sane size, and the file's vertex count.
  if (mesh.n_faces() == 0 || mesh.n_vertices() != loaded->report.file_vertices) __builtin_trap();
  for (auto v : mesh.vertices())
    if (!position(mesh, v).allFinite()) __builtin_trap();
  const double across = bounding_box_diagonal(mesh);
  if (!(across >= kMinMeshSize && across <= kMaxMeshSize)) __builtin_trap();
  return 0;
}
