#include "selection/mesh.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "selection/atomic_file.h"

namespace sketchbone::selection {

namespace {

namespace fs = std::filesystem;

// Collects what an OpenMesh reader finds as a plain polygon soup, in file order, so that
// sketchbone (not the reader) decides what to do with non-manifold or broken faces.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> faces;

  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    return add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2]));
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    points.emplace_back(p[0], p[1], p[2]);
    return OpenMesh::VertexHandle(static_cast<int>(points.size()) - 1);
  }
  OpenMesh::VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  OpenMesh::HalfedgeHandle add_edge(OpenMesh::VertexHandle, OpenMesh::VertexHandle) override {
    return OpenMesh::HalfedgeHandle();
  }
  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    std::vector<int> f;
    f.reserve(indices.size());
    for (const auto& v : indices) f.push_back(v.idx());
    faces.push_back(std::move(f));
    return OpenMesh::FaceHandle(static_cast<int>(faces.size()) - 1);
  }
  OpenMesh::FaceHandle add_face(OpenMesh::HalfedgeHandle) override {
    return OpenMesh::FaceHandle();
  }
  void set_point(OpenMesh::VertexHandle v, const OpenMesh::Vec3f& p) override {
    if (v.idx() >= 0 && v.idx() < static_cast<int>(points.size()))
      points[v.idx()] = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  // Attributes the soup does not keep.
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(OpenMesh::FaceHandle, int) override {}
  void set_halfedge(OpenMesh::VertexHandle, OpenMesh::HalfedgeHandle) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(OpenMesh::VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(OpenMesh::HalfedgeHandle, OpenMesh::HalfedgeHandle) override {}
  void set_face(OpenMesh::HalfedgeHandle, OpenMesh::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(OpenMesh::HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  bool is_triangle_mesh() const override { return false; }
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return faces.size(); }
  size_t n_edges() const override { return 0; }
};

void silence_openmesh() {
  // OpenMesh reports through global streams; sketchbone reports through LoadReport.
  omerr().disable();
  omlog().disable();
  omout().disable();
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool supported_extension(const std::string& ext) {
  return ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl";
}

std::string plural(std::size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// How many vertices the file says it has (OBJ: its `v` lines; OFF and PLY: their
// headers), or -1 where the format does not say (STL). OpenMesh's readers skip vertex
// lines they cannot parse, which would shift every later index without a word.
long declared_vertex_count(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (ext == ".obj") {
    long n = 0;
    while (std::getline(in, line))
      if (line.size() > 1 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) ++n;
    return n;
  }
  if (ext == ".off") {
    // Header keyword (OFF, COFF, NOFF, ...), then the counts, skipping comments.
    bool keyword = false;
    while (std::getline(in, line)) {
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      std::string first;
      if (!(ls >> first)) continue;
      if (!keyword && first.find("OFF") != std::string::npos) {
        keyword = true;
        long n = 0;
        if (ls >> n) return n;  // counts on the keyword's line
        continue;
      }
      try {
        return std::stol(first);
      } catch (const std::exception&) {
        return -1;
      }
    }
    return -1;
  }
  if (ext == ".ply") {
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string a, b;
      long n = 0;
      if (ls >> a >> b >> n && a == "element" && b == "vertex") return n;
      if (line.rfind("end_header", 0) == 0) break;
    }
  }
  return -1;
}

bool has_non_finite_token(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string token;
  while (in >> token) {
    std::string t;
    for (char c : token) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
    if (t.rfind("nan", 0) == 0 || t == "inf" || t == "infinity") return true;
  }
  return false;
}

}  // namespace

void update_normals(Mesh& mesh) {
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const Eigen::Vector3d a = position(mesh, mesh.from_vertex_handle(h));
    const Eigen::Vector3d b = position(mesh, mesh.to_vertex_handle(h));
    const Eigen::Vector3d c = position(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    mesh.set_normal(f, to_point(len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero()));
  }
  for (auto v : mesh.vertices()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (auto f : mesh.vf_range(v)) {
      auto h = mesh.halfedge_handle(f);
      const Eigen::Vector3d a = position(mesh, mesh.from_vertex_handle(h));
      const Eigen::Vector3d b = position(mesh, mesh.to_vertex_handle(h));
      const Eigen::Vector3d c = position(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
      sum += (b - a).cross(c - a);  // twice the area times the unit normal
    }
    const double len = sum.norm();
    mesh.set_normal(v, to_point(len > 0 ? Eigen::Vector3d(sum / len) : Eigen::Vector3d::Zero()));
  }
}

double bounding_box_diagonal(const Mesh& mesh) {
  if (mesh.n_vertices() == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (auto v : mesh.vertices()) {
    lo = lo.cwiseMin(position(mesh, v));
    hi = hi.cwiseMax(position(mesh, v));
  }
  return (hi - lo).norm();
}

double mean_edge_length(const Mesh& mesh) {
  if (mesh.n_edges() == 0) return 0;
  double sum = 0;
  for (auto e : mesh.edges()) sum += mesh.calc_edge_length(e);
  return sum / static_cast<double>(mesh.n_edges());
}

Result<LoadedMesh> mesh_from_triangles(const std::vector<Eigen::Vector3d>& vertices,
                                       const std::vector<std::vector<int>>& polygons,
                                       const LoadOptions& options) {
  silence_openmesh();
  LoadedMesh out;
  LoadReport& report = out.report;
  report.file_vertices = vertices.size();
  report.file_faces = polygons.size();
  if (vertices.empty() || polygons.empty()) {
    return make_error("empty_mesh", "the mesh has " + plural(vertices.size(), "vertex") + " and " +
                                        plural(polygons.size(), "face") +
                                        ": load a file with at least one triangle");
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      return make_error("invalid_coordinates",
                        "vertex " + std::to_string(i) +
                            " has a NaN or infinite coordinate: repair the file and load it again");
    }
  }

  Mesh& mesh = out.mesh;
  mesh.reserve(vertices.size(), 3 * polygons.size() / 2, polygons.size());
  std::vector<VertexHandle> handles;
  handles.reserve(vertices.size());
  for (const auto& p : vertices) handles.push_back(mesh.add_vertex(to_point(p)));

  const int n = static_cast<int>(vertices.size());
  std::vector<VertexHandle> tri(3);
  for (const auto& poly : polygons) {
    if (poly.size() < 3) {
      ++report.dropped_degenerate;
      continue;
    }
    if (poly.size() > 3) ++report.triangulated_polygons;
    // Fan triangulation: the polygons in the meshes we read are small and convex.
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const int a = poly[0], b = poly[k], c = poly[k + 1];
      if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n || a == b || b == c || a == c) {
        ++report.dropped_degenerate;
        continue;
      }
      tri[0] = handles[a];
      tri[1] = handles[b];
      tri[2] = handles[c];
      if (!mesh.add_face(tri).is_valid()) ++report.dropped_non_manifold;
    }
  }
  if (report.dropped_non_manifold > 0 && !options.drop_non_manifold_faces) {
    return make_error("non_manifold_mesh",
                      plural(report.dropped_non_manifold, "face") +
                          " would make the mesh non-manifold or inconsistently oriented: "
                          "repair the mesh (or allow dropping such faces)");
  }
  if (mesh.n_faces() == 0) {
    return make_error("empty_mesh",
                      "no face of the file could be used (" +
                          plural(report.dropped_degenerate, "degenerate face") + ", " +
                          plural(report.dropped_non_manifold, "non-manifold face") + ")");
  }
  for (auto e : mesh.edges())
    if (mesh.is_boundary(e)) ++report.boundary_edges;
  for (auto v : mesh.vertices())
    if (mesh.valence(v) == 0) ++report.isolated_vertices;

  if (report.triangulated_polygons)
    report.warnings.push_back(plural(report.triangulated_polygons, "polygon") +
                              " with more than three corners were split into triangles");
  if (report.dropped_degenerate)
    report.warnings.push_back(plural(report.dropped_degenerate, "degenerate face") +
                              " (a repeated or missing vertex) were dropped");
  if (report.dropped_non_manifold)
    report.warnings.push_back(plural(report.dropped_non_manifold, "face") +
                              " that would make the mesh non-manifold or flip its orientation "
                              "were dropped");
  if (report.boundary_edges)
    report.warnings.push_back("the mesh has holes (" +
                              plural(report.boundary_edges, "boundary edge") +
                              "): cuts that reach a hole are open");
  if (report.isolated_vertices)
    report.warnings.push_back(plural(report.isolated_vertices, "vertex") +
                              " belong to no face and are ignored");
  update_normals(mesh);
  return out;
}

Result<LoadedMesh> load_mesh(const std::string& path, const LoadOptions& options) {
  silence_openmesh();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return make_error("unreadable_mesh",
                      "cannot read the mesh '" + path + "': no such file (check the path)");
  }
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return make_error("unreadable_mesh", "cannot open the mesh '" + path + "'");
  }
  const std::string ext = lower_extension(path);
  if (!supported_extension(ext)) {
    return make_error("unsupported_format", "cannot read '" + path + "': the extension '" + ext +
                                                "' is not one of .obj .off .ply .stl");
  }
  SoupImporter soup;
  OpenMesh::IO::Options read_options;
  bool read_ok = false;
  try {
    read_ok = OpenMesh::IO::IOManager().read(path, soup, read_options);
  } catch (const std::exception& e) {
    return make_error("unreadable_mesh", "reading '" + path + "' failed: " + e.what());
  }
  if (!read_ok) {
    return make_error("unreadable_mesh", "'" + path + "' is not a readable " + ext.substr(1) +
                                             " file: check its contents");
  }
  const long declared = declared_vertex_count(path, ext);
  if (declared >= 0 && declared != static_cast<long>(soup.points.size())) {
    if (has_non_finite_token(path)) {
      return make_error("invalid_coordinates", "'" + path +
                                                   "' has a NaN or infinite coordinate: repair "
                                                   "the file and load it again");
    }
    return make_error("unreadable_mesh", "'" + path + "' declares " + std::to_string(declared) +
                                             " vertices but only " +
                                             std::to_string(soup.points.size()) +
                                             " could be read: check the file");
  }
  auto built = mesh_from_triangles(soup.points, soup.faces, options);
  const bool lost_faces = built.ok() && built->report.dropped_degenerate > 0;
  if ((!built.ok() || lost_faces) && has_non_finite_token(path)) {
    // A reader may stop at, or skip, a number it cannot parse.
    return make_error("invalid_coordinates", "'" + path +
                                                 "' has a NaN or infinite coordinate: repair the "
                                                 "file and load it again");
  }
  if (!built.ok()) {
    const Error& e = built.error();
    return make_error(e.code, "'" + path + "': " + e.message);
  }
  return built;
}

namespace {

// OBJ, OFF and PLY are written here at full double precision (OpenMesh's writers go
// through floats); STL, which stores floats anyway, through OpenMesh.
bool write_text_mesh(const Mesh& mesh, const std::string& path, const std::string& ext) {
  std::ofstream out(path, std::ios::binary);
  out << std::setprecision(17);
  if (ext == ".off") {
    out << "OFF\n" << mesh.n_vertices() << ' ' << mesh.n_faces() << " 0\n";
  } else if (ext == ".ply") {
    out << "ply\nformat ascii 1.0\ncomment written by sketchbone\nelement vertex "
        << mesh.n_vertices()
        << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
        << mesh.n_faces() << "\nproperty list uchar int vertex_indices\nend_header\n";
  } else {
    out << "# written by sketchbone\n";
  }
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    if (ext == ".obj") out << "v ";
    out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  }
  for (auto f : mesh.faces()) {
    out << (ext == ".obj" ? "f" : "3");
    for (auto v : mesh.fv_range(f)) out << ' ' << v.idx() + (ext == ".obj" ? 1 : 0);
    out << '\n';
  }
  out.close();
  return static_cast<bool>(out);
}

bool write_with_openmesh(const Mesh& mesh, const std::string& path) {
  OpenMesh::IO::Options opt;
  opt += OpenMesh::IO::Options::Binary;
  return OpenMesh::IO::write_mesh(mesh, path, opt, /*precision=*/17);
}

}  // namespace

Status save_mesh(const Mesh& mesh, const std::string& path) {
  silence_openmesh();
  const std::string ext = lower_extension(path);
  if (!supported_extension(ext)) {
    return make_error("unsupported_format", "cannot write '" + path + "': the extension '" + ext +
                                                "' is not one of .obj .off .ply .stl");
  }
  return write_atomically(path, [&](const std::string& tmp) {
    if (ext != ".stl") return write_text_mesh(mesh, tmp, ext);
    if (!write_with_openmesh(mesh, tmp)) return false;
    std::error_code ec;
    return fs::file_size(tmp, ec) > 0 && !ec;  // OpenMesh may leave an empty file on failure
  });
}

Status save_colored_ply(const Mesh& mesh, const std::vector<Eigen::Vector3f>& colors,
                        const std::string& path) {
  assert(colors.size() == mesh.n_vertices() && "one colour per vertex");
  return write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << "ply\nformat ascii 1.0\ncomment written by sketchbone\n"
        << "element vertex " << mesh.n_vertices() << "\n"
        << "property double x\nproperty double y\nproperty double z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "element face " << mesh.n_faces() << "\n"
        << "property list uchar int vertex_indices\nend_header\n";
    out << std::setprecision(17);
    auto to_byte = [](float c) {
      return static_cast<int>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
    };
    for (auto v : mesh.vertices()) {
      const auto& p = mesh.point(v);
      const auto& c = colors[v.idx()];
      out << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << to_byte(c.x()) << ' ' << to_byte(c.y())
          << ' ' << to_byte(c.z()) << '\n';
    }
    for (auto f : mesh.faces()) {
      out << 3;
      for (auto v : mesh.fv_range(f)) out << ' ' << v.idx();
      out << '\n';
    }
    out.close();
    return static_cast<bool>(out);
  });
}

}  // namespace sketchbone::selection
