#include "selection/mesh.h"

#include <fstream>
#include <sstream>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

namespace fs = std::filesystem;
using selection::load_mesh;

class MeshFiles : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return tmp_.write(name, text);
  }
  TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

// A tetrahedron; vertex 0 is written first so vertex order can be checked.
const char* kTetVertices =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";

TEST_F(MeshFiles, ObjFaceFormsLoadWithTheFilesVertexOrder) {
  const std::vector<std::string> forms = {
      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
      "f 1/1 3/3 2/2\nf 1/1 2/2 4/1\nf 1/1 4/1 3/3\nf 2/2 3/3 4/1\n",
      "f 1//1 3//1 2//1\nf 1//1 2//1 4//1\nf 1//1 4//1 3//1\nf 2//1 3//1 4//1\n",
      "f 1/1/1 3/3/1 2/2/1\nf 1/1/1 2/2/1 4/1/1\nf 1/1/1 4/1/1 3/3/1\nf 2/2/1 3/3/1 4/1/1\n"};
  for (std::size_t i = 0; i < forms.size(); ++i) {
    auto m =
        load_mesh(write("tet" + std::to_string(i) + ".obj", std::string(kTetVertices) + forms[i]));
    ASSERT_TRUE(m.ok()) << "form " << i << ": " << m.error().message;
    EXPECT_EQ(m->mesh.n_vertices(), 4u);
    EXPECT_EQ(m->mesh.n_faces(), 4u);
    EXPECT_EQ(m->report.boundary_edges, 0u);
    EXPECT_EQ(selection::position(m->mesh, selection::VertexHandle(1)), Vector3d(1, 0, 0));
    EXPECT_EQ(selection::position(m->mesh, selection::VertexHandle(3)), Vector3d(0, 0, 1));
  }
}

TEST_F(MeshFiles, OffCoffPlyAndStlLoad) {
  const std::string off =
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string coff =
      "COFF\n4 4 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n0 0 1 9 9 9 255\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  std::string stl = "solid t\n";
  const double v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& f :
       std::vector<std::array<int, 3>>{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int k : f)
      stl += "vertex " + std::to_string(v[k][0]) + " " + std::to_string(v[k][1]) + " " +
             std::to_string(v[k][2]) + "\n";
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid t\n";
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"t.off", off}, {"c.off", coff}, {"t.ply", ply}, {"t.stl", stl}}) {
    auto m = load_mesh(write(name, text));
    ASSERT_TRUE(m.ok()) << name << ": " << m.error().message;
    EXPECT_EQ(m->mesh.n_vertices(), 4u) << name;
    EXPECT_EQ(m->mesh.n_faces(), 4u) << name;
  }
}

TEST_F(MeshFiles, ErrorsHaveStableCodes) {
  EXPECT_EQ(load_mesh((dir_ / "missing.obj").string()).error().code, "unreadable_mesh");
  EXPECT_EQ(load_mesh(write("m.xyz", "1 2 3\n")).error().code, "unsupported_format");
  EXPECT_EQ(load_mesh(write("empty.obj", "")).error().code, "empty_mesh");
  EXPECT_EQ(load_mesh(write("verts.obj", "v 0 0 0\nv 1 0 0\n")).error().code, "empty_mesh");
  EXPECT_EQ(load_mesh(write("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).error().code,
            "invalid_coordinates");
  EXPECT_EQ(
      load_mesh(write("inf.off", "OFF\n3 1 0\n0 0 inf\n1 0 0\n0 1 0\n3 0 1 2\n")).error().code,
      "invalid_coordinates");
  EXPECT_EQ(load_mesh(write("garbage.off", "OFF\nthis is not a mesh\n")).ok(), false);
  EXPECT_FALSE(load_mesh(dir_.string()).ok());  // a folder
}

TEST_F(MeshFiles, NonManifoldFacesAreDroppedAndReportedOrRefused) {
  // Three triangles on the edge 0-1: the third cannot join a manifold mesh.
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  auto dropped = load_mesh(write("nm.obj", text));
  ASSERT_TRUE(dropped.ok());
  EXPECT_EQ(dropped->mesh.n_faces(), 2u);
  EXPECT_EQ(dropped->report.dropped_non_manifold, 1u);
  EXPECT_FALSE(dropped->report.warnings.empty());
  EXPECT_GT(dropped->report.boundary_edges, 0u);  // an open mesh is reported as having holes
  selection::LoadOptions strict;
  strict.drop_non_manifold_faces = false;
  EXPECT_EQ(load_mesh(write("nm2.obj", text), strict).error().code, "non_manifold_mesh");
  // Degenerate faces (a repeated or missing vertex) are dropped and counted too.
  auto degenerate = selection::mesh_from_triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                                   {{0, 1, 2}, {0, 0, 1}, {0, 1, 7}, {1, 2}});
  ASSERT_TRUE(degenerate.ok());
  EXPECT_EQ(degenerate->report.dropped_degenerate, 3u);
  EXPECT_EQ(degenerate->mesh.n_faces(), 1u);
}

TEST_F(MeshFiles, QuadsAreSplitAndIsolatedVerticesKept) {
  auto m = load_mesh(write("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3 4\n"));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->mesh.n_faces(), 2u);
  EXPECT_EQ(m->mesh.n_vertices(), 5u);  // indices of the file stay valid
  EXPECT_EQ(m->report.triangulated_polygons, 1u);
  EXPECT_EQ(m->report.isolated_vertices, 1u);
}

TEST_F(MeshFiles, SaveRoundTripsExactlyAndIsAtomic) {
  const auto shape = selection::make_bump_cylinder(0.25, 2.0, 0.1, {2000});
  for (const char* ext : {".obj", ".off", ".ply", ".stl"}) {
    const std::string path = (dir_ / (std::string("out") + ext)).string();
    ASSERT_TRUE(selection::save_mesh(shape.mesh, path).ok()) << ext;
    auto back = load_mesh(path);
    ASSERT_TRUE(back.ok()) << ext;
    EXPECT_EQ(back->mesh.n_faces(), shape.mesh.n_faces()) << ext;
    if (std::string(ext) == ".stl") continue;  // STL has no shared vertices, no order
    ASSERT_EQ(back->mesh.n_vertices(), shape.mesh.n_vertices()) << ext;
    // Written with 17 digits and read in double precision: every coordinate comes back
    // exactly.
    for (auto v : shape.mesh.vertices())
      ASSERT_EQ(selection::position(back->mesh, v), selection::position(shape.mesh, v)) << ext;
    // A loaded mesh saved again is read back identically.
    const std::string again = (dir_ / (std::string("again") + ext)).string();
    ASSERT_TRUE(selection::save_mesh(back->mesh, again).ok());
    auto twice = load_mesh(again);
    ASSERT_TRUE(twice.ok());
    for (auto v : back->mesh.vertices())
      ASSERT_EQ(selection::position(back->mesh, v), selection::position(twice->mesh, v)) << ext;
  }
  // A failed write leaves nothing behind.
  EXPECT_EQ(
      selection::save_mesh(shape.mesh, (dir_ / "no_such_dir" / "x.obj").string()).error().code,
      "write_failed");
  EXPECT_EQ(selection::save_mesh(shape.mesh, (dir_ / "x.abc").string()).error().code,
            "unsupported_format");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    files += e.path().filename().string().starts_with(".sketchbone-tmp");
  EXPECT_EQ(files, 0u);
}

// Every mesh in ../shared/data loads with the vertex and face counts of MANIFEST.tsv.
TEST(SharedData, EveryMeshMatchesTheManifest) {
  SKETCHBONE_REQUIRE_SHARED_DATA(dir);
  std::ifstream manifest(dir + "/MANIFEST.tsv");
  ASSERT_TRUE(manifest) << "MANIFEST.tsv missing in " << dir;
  std::string line;
  std::getline(manifest, line);  // header
  int checked = 0;
  while (std::getline(manifest, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    ASSERT_GE(cols.size(), 8u) << line;
    const std::string path = dir + "/" + cols[0];
    auto m = load_mesh(path);
    ASSERT_TRUE(m.ok()) << cols[0] << ": " << m.error().message;
    EXPECT_EQ(m->mesh.n_vertices(), std::stoul(cols[6])) << cols[0];
    EXPECT_EQ(m->mesh.n_faces(), std::stoul(cols[7])) << cols[0];
    EXPECT_EQ(m->report.dropped_non_manifold + m->report.dropped_degenerate, 0u) << cols[0];
    EXPECT_EQ(m->report.boundary_edges, 0u) << cols[0];
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

}  // namespace
}  // namespace sketchbone::testing
