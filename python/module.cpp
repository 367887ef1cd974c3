// The Python module `sketchbone`: the session engine (session/session.h) for scripts. A
// call's options are read as a session file's step is (session/codec.h), so the module
// checks what the file format checks, with the same limits; errors are sketchbone.Error
// carrying the stable code; heavy work runs with the GIL released.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/shapes.h"
#include "session/codec.h"
#include "session/report.h"
#include "session/selection_export.h"
#include "session/session.h"

namespace py = pybind11;
using nlohmann::json;

namespace sketchbone::python {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Pixels = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// sketchbone.Error: a RuntimeError with `code` (a stable snake_case word) and `message`.
PyObject* error_type = nullptr;

// An Error on its way to Python (translated to sketchbone.Error with the GIL held).
struct CodedError : std::runtime_error {
  CodedError(std::string c, const std::string& message) : std::runtime_error(message), code(std::move(c)) {}
  std::string code;
};

[[noreturn]] void raise(const Error& error) { throw CodedError(error.code, error.message); }
void check(const Status& status) {
  if (!status.ok()) raise(status.error());
}

Points to_array(const std::vector<Vector3d>& points) {
  Points a(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) a.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return a;
}

Points points_of(const Mesh& mesh) {
  Points a(static_cast<Eigen::Index>(mesh.n_vertices()), 3);
  for (auto v : mesh.vertices()) a.row(v.idx()) = position(mesh, v).transpose();
  return a;
}

py::object to_python(const json& j) {
  return py::module_::import("json").attr("loads")(j.dump(-1, ' ', false, json::error_handler_t::replace));
}

// A call's arguments as JSON: dicts, lists, tuples, numbers, strings, booleans, None, and
// numpy arrays and scalars (through tolist()); a number that is not finite becomes null,
// which the codec refuses where it wants a number, naming the value.
json to_json(py::handle o, int depth = 0) {
  if (depth > 32) throw CodedError("invalid_argument", "an option nested more than 32 deep");
  if (o.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(o)) return o.cast<bool>();
  if (py::isinstance<py::int_>(o)) {
    const long long v = PyLong_AsLongLong(o.ptr());
    if (v == -1 && PyErr_Occurred()) {  // beyond 64 bits: a number no option takes
      PyErr_Clear();
      return o.cast<double>();
    }
    return v;
  }
  if (py::isinstance<py::float_>(o)) {
    const double v = o.cast<double>();
    return std::isfinite(v) ? json(v) : json(nullptr);
  }
  if (py::isinstance<py::str>(o)) return o.cast<std::string>();
  if (py::isinstance<py::dict>(o)) {
    json j = json::object();
    for (auto [key, value] : o.cast<py::dict>()) j[py::str(key).cast<std::string>()] = to_json(value, depth + 1);
    return j;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    json j = json::array();
    for (py::handle item : o) j.push_back(to_json(item, depth + 1));
    return j;
  }
  if (py::hasattr(o, "tolist")) return to_json(o.attr("tolist")(), depth + 1);
  throw CodedError("invalid_argument",
                   "cannot read a " + py::str(py::type::of(o).attr("__name__")).cast<std::string>() +
                       " as a number, list or option");
}

// Refuses a keyword argument that the call does not take (a session file ignores keys of
// later versions; a script's misspelt option should not pass unseen).
void expect_only(const py::dict& options, std::initializer_list<const char*> names, const char* call) {
  for (auto item : options) {
    const std::string key = py::str(item.first).cast<std::string>();
    bool known = false;
    std::string list;
    for (const char* name : names) {
      known |= key == name;
      list += std::string(list.empty() ? "" : ", ") + name;
    }
    if (!known)
      throw CodedError("invalid_argument", std::string(call) + " takes no option '" + key + "' (it takes " + list + ")");
  }
}

// The step {kind: options}, read as a session file's step is read.
session::Step read_step(const std::string& kind, const json& options) {
  session::ReadFailure failure;
  auto step = session::read_step_text(json{{kind, options}}.dump(), &failure);
  if (!step.ok()) {
    const std::string where = failure.pointer.empty() ? "" : " (at " + failure.pointer + ")";
    throw CodedError("invalid_argument", step.error().message + where);
  }
  return std::move(step).value();
}

Camera camera_from(const Vector3d& eye, const Vector3d& target, const Vector3d& up, double fov_y_deg,
                   int width, int height, double ortho_height, double near_clip) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.fov_y_deg = fov_y_deg;
  c.width = width;
  c.height = height;
  c.ortho_height = ortho_height;
  c.near_clip = near_clip;
  check(validate_camera(c));
  return c;
}

// A selection as Python sees it: arrays of its planes, cuts, skeleton, joints and ROI.
struct SelectionView {
  Points plane_points, plane_normals, skeleton, joints;
  std::vector<Points> cuts;
  std::vector<bool> cuts_closed;
  std::vector<int> roi;
  int interpretation = 0, interpretations = 1;
  std::vector<std::string> warnings;
  py::object report;  // the report's "selection" (session/report.h), as a dict
};

// One session, used from one Python thread at a time (its calls take the lock, the GIL
// released while they work).
class PySession {
 public:
  explicit PySession(std::unique_ptr<session::Session> s) : s_(std::move(s)) {}

  static std::unique_ptr<PySession> open(const std::string& path, const std::string& builtin, int faces) {
    if (path.empty() == builtin.empty())
      throw CodedError("invalid_argument", "open a mesh file (a path) or a bundled shape (builtin=NAME)");
    json mesh = path.empty() ? json{{"builtin", builtin}, {"faces", faces}} : json(path);
    // The mesh source as a session file reads it (the faces' limits).
    json session = {{"format", "sketchbone-session/1"}, {"mesh", mesh}, {"camera", default_camera()}, {"steps", json::array()}};
    session::ReadFailure failure;
    auto spec = session::read_session_text(session.dump(), "", &failure);
    if (!spec.ok()) throw CodedError("invalid_argument", spec.error().message);
    auto opened = [&] {
      py::gil_scoped_release release;
      return session::Session::open(spec->mesh);
    }();
    if (!opened.ok()) raise(opened.error());
    return std::make_unique<PySession>(std::move(opened).value());
  }

  static std::unique_ptr<PySession> from_arrays(const py::array& vertex_array, const py::array& face_array,
                                                const std::string& name) {
    // Faces are whole numbers: a float array is refused, not rounded; an index that names no
    // vertex is dropped with its face (reported), as a file's is.
    if (face_array.dtype().kind() != 'i' && face_array.dtype().kind() != 'u')
      throw CodedError("invalid_argument", "faces are an integer array (f, 3) of vertex indices");
    const auto vertices = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(vertex_array);
    const auto faces = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(face_array);
    if (!vertices || vertices.ndim() != 2 || vertices.shape(1) != 3)
      throw CodedError("invalid_argument", "vertices are an array (n, 3) of coordinates");
    if (!faces || faces.ndim() != 2 || faces.shape(1) != 3)
      throw CodedError("invalid_argument", "faces are an integer array (f, 3) of vertex indices");
    const auto v = vertices.unchecked<2>();
    const auto f = faces.unchecked<2>();
    std::vector<Vector3d> points(static_cast<std::size_t>(v.shape(0)));
    for (py::ssize_t i = 0; i < v.shape(0); ++i) points[i] = Vector3d(v(i, 0), v(i, 1), v(i, 2));
    const auto n = static_cast<long long>(points.size());
    std::vector<std::vector<int>> polygons(static_cast<std::size_t>(f.shape(0)));
    for (py::ssize_t t = 0; t < f.shape(0); ++t)
      for (int k = 0; k < 3; ++k)
        polygons[t].push_back(f(t, k) >= 0 && f(t, k) < n ? static_cast<int>(f(t, k)) : -1);
    auto opened = [&]() -> Result<std::unique_ptr<session::Session>> {
      py::gil_scoped_release release;
      auto mesh = mesh_from_triangles(points, polygons);
      if (!mesh.ok()) return mesh.error();
      session::MeshSource source;
      source.path = name;
      return session::Session::open(std::move(mesh->mesh), source, std::move(mesh->report));
    }();
    if (!opened.ok()) raise(opened.error());
    return std::make_unique<PySession>(std::move(opened).value());
  }

  // Runs f on the session with the lock held and the GIL released; its Status raised.
  template <typename F>
  void run(F&& f) {
    Status status = ok_status();
    {
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      status = f(*s_);
    }
    check(status);
  }
  // Runs f (C++ only: it may not touch a Python object) on the session with the lock held
  // and the GIL released, and returns what it made; Python objects are made from it after.
  // (Taking the lock with the GIL held could deadlock against a thread that holds the lock
  // and waits for the GIL.)
  template <typename F>
  auto read(F&& f) const {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return f(static_cast<const session::Session&>(*s_));
  }
  template <typename F>
  auto write(F&& f) {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return f(*s_);
  }

  void select(const py::object& strokes, const py::dict& options) {
    expect_only(options, {"bones", "anchors", "method", "end_planes", "weights", "alpha", "prune", "root_band"},
                "select");
    json o = to_json(options);
    o["strokes"] = to_json(strokes);
    auto step = std::get<session::SelectStep>(read_step("select", o));
    run([&](session::Session& s) { return s.select(step.request); });
  }
  void deform(const py::object& target, const std::string& skinning, std::optional<bool> resolve) {
    json o = {{"target", to_json(target)}, {"skinning", skinning}};
    if (resolve) o["resolve_intersections"] = *resolve;
    auto step = std::get<session::DeformStep>(read_step("deform", o));
    run([&](session::Session& s) {
      const auto keep = s.auto_resolve();
      if (step.resolve) s.set_auto_resolve(*step.resolve);
      Status status = s.deform(step.target, step.skinning);
      s.set_auto_resolve(keep);
      return status;
    });
  }
  void resolve(const py::dict& options) {
    expect_only(options, {"pose", "surface", "meet", "max_fit_loss_px", "max_passes"}, "resolve");
    auto step = std::get<session::ResolveStep>(read_step("resolve_intersections", to_json(options)));
    run([&](session::Session& s) { return s.resolve_intersections(step.options); });
  }
  void set_auto_resolve(const py::object& options) {
    std::optional<deform::ResolveOptions> o;
    if (!options.is_none() && !(py::isinstance<py::bool_>(options) && !options.cast<bool>())) {
      if (py::isinstance<py::dict>(options))
        expect_only(options, {"pose", "surface", "meet", "max_fit_loss_px", "max_passes"}, "set_auto_resolve");
      const json j = py::isinstance<py::bool_>(options) ? json::object() : to_json(options);
      o = std::get<session::ResolveStep>(read_step("resolve_intersections", j)).options;
    }
    write([&](session::Session& s) {
      s.set_auto_resolve(o);
      return 0;
    });
  }

  SelectionView selection() const {
    struct Made {
      SelectionView view;
      json report;
      bool none = false;
    };
    Made made = read([](const session::Session& s) {
      Made m;
      const session::Chain* chain = s.state().chain();
      if (!chain) {
        m.none = true;
        return m;
      }
      const selection::Selection& sel = *chain->selection;
      SelectionView& v = m.view;
      std::vector<Vector3d> points, normals;
      for (const auto& p : sel.planes) {
        points.push_back(p.point);
        normals.push_back(p.normal);
      }
      v.plane_points = to_array(points);
      v.plane_normals = to_array(normals);
      for (const auto& cut : sel.cuts) {
        v.cuts.push_back(to_array(cut.polygon));
        v.cuts_closed.push_back(cut.closed);
      }
      v.skeleton = to_array(sel.skeleton);
      v.joints = to_array(chain->joints.positions);
      v.roi = sel.roi.vertices;
      v.interpretation = sel.interpretation;
      v.interpretations = sel.interpretations;
      v.warnings = sel.warnings;
      m.report = session::selection_json(sel, chain->joints);
      return m;
    });
    if (made.none) throw CodedError("no_selection", "there is no selection yet: select first");
    made.view.report = to_python(made.report);
    return std::move(made.view);
  }

  Points positions() const {
    return read([](const session::Session& s) {
      const auto& posed = s.state().positions;
      return posed ? to_array(*posed) : points_of(s.mesh());
    });
  }
  Points rest_positions() const {
    return read([](const session::Session& s) { return points_of(s.mesh()); });
  }
  Triangles faces() const {
    return read([](const session::Session& s) {
      const Mesh& mesh = s.mesh();
      Triangles t(static_cast<Eigen::Index>(mesh.n_faces()), 3);
      for (auto f : mesh.faces()) {
        int k = 0;
        for (auto v : mesh.fv_range(f)) t(f.idx(), k++) = v.idx();
      }
      return t;
    });
  }
  // A report of the current state as JSON (null: none), a dict in Python.
  template <typename F>
  py::object report(F&& f) const {
    const json j = read(std::forward<F>(f));
    return j.is_null() ? py::none() : to_python(j);
  }
  py::object deform_report() const {
    return report([](const session::Session& s) {
      return s.state().deform ? session::deform_json(s, s.state()) : json();
    });
  }
  py::object resolve_report() const {
    return report([](const session::Session& s) {
      return s.state().resolve ? session::resolve_json(*s.state().resolve) : json();
    });
  }
  // Chain k's number checked, or Error{no_such_chain} (raised with the GIL held).
  void check_chain(int k) const {
    const std::size_t chains = read([](const session::Session& s) { return s.state().chains.size(); });
    if (k < 0 || static_cast<std::size_t>(k) >= chains)
      throw CodedError("no_such_chain", "there is no chain " + std::to_string(k) + " (the session has " +
                                            std::to_string(chains) + ")");
  }
  Points chain_joints(int k) const {
    check_chain(k);
    return read([k](const session::Session& s) { return to_array(s.chain_joints(s.state(), k)); });
  }
  py::object chain_parent(int k) const {
    check_chain(k);
    return report([k](const session::Session& s) { return session::parent_json(s.state().chains[k].parent); });
  }

  // The skeleton tree: its bones (global order, parents first) with their names (those of
  // the glTF export), parents (-1: the fixed rest of the mesh) and rest joints.
  py::list bones() const {
    struct Bone {
      std::string name;
      int chain, bone, parent;
      Vector3d head, tail;
    };
    const std::vector<Bone> made = read([](const session::Session& s) {
      std::vector<Bone> out;
      const auto& tree = s.state().tree;
      if (!tree) return out;
      for (std::size_t c = 0; c < tree->chains.size(); ++c) {
        const auto& chain = tree->chains[c];
        for (int b = 0; b < chain.rig->bones(); ++b)
          out.push_back({"chain" + std::to_string(c) + "_bone" + std::to_string(b), static_cast<int>(c), b,
                         b > 0 ? tree->first_bone[c] + b - 1 : tree->global_bone(chain.parent),
                         chain.rig->joints[b], chain.rig->joints[b + 1]});
      }
      return out;
    });
    py::list out;
    for (const Bone& b : made) {
      py::dict bone;
      bone["name"] = b.name;
      bone["chain"] = b.chain;
      bone["bone"] = b.bone;
      bone["parent"] = b.parent;
      bone["head"] = b.head;
      bone["tail"] = b.tail;
      out.append(bone);
    }
    return out;
  }
  // Every vertex's skin weights: column 0 the fixed rest of the mesh, column 1 + g bone g.
  Eigen::MatrixXd skin_weights() const {
    return read([](const session::Session& s) {
      const auto& tree = s.state().tree;
      const auto n = static_cast<Eigen::Index>(s.mesh().n_vertices());
      Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, 1 + (tree ? tree->bones() : 0));
      if (!tree) return w;
      for (Eigen::Index v = 0; v < n; ++v)
        for (const deform::Share* sh = tree->begin(static_cast<int>(v)); sh != tree->end(static_cast<int>(v)); ++sh)
          w(v, 1 + sh->bone) += sh->weight;
      return w;
    });
  }
  // Each bone's whole motion now, as a 4x4 matrix taking rest points to posed ones.
  std::vector<Eigen::Matrix4d> bone_motions() const {
    return read([](const session::Session& s) {
      const auto& st = s.state();
      std::vector<Eigen::Matrix4d> out;
      if (!st.tree) return out;
      for (const RigidMotion& m : deform::tree_motions(*st.tree, st.poses())) {
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        t.topLeftCorner<3, 3>() = m.rotation.toRotationMatrix();
        t.topRightCorner<3, 1>() = m.translation;
        out.push_back(t);
      }
      return out;
    });
  }
  // What resolving's surface stage moved beyond the skinning, per vertex (None: nothing).
  py::object surface_moves() const {
    const auto moves = read([](const session::Session& s) { return s.state().surface_moves; });
    if (!moves) return py::none();
    return py::cast(to_array(*moves));
  }

  void save_mesh(const std::string& path) {
    run([&](session::Session& s) { return sketchbone::save_mesh(s.current_mesh(), path); });
  }
  void save_selection(const std::string& path) {
    run([&](session::Session& s) -> Status {
      if (!s.state().chain()) return make_error("no_selection", "there is no selection to save: select first");
      return session::save_selection(s.mesh(), *s.state().chain()->selection, path);
    });
  }

  static json default_camera() {
    return {{"eye", {0, 0, 5}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov_y_deg", 40},
            {"width", 1024}, {"height", 768}};
  }

  std::unique_ptr<session::Session> s_;
  mutable std::mutex mutex_;
};

}  // namespace
}  // namespace sketchbone::python

PYBIND11_MODULE(sketchbone, m) {
  using namespace sketchbone;
  using namespace sketchbone::python;
  m.doc() =
      "sketchbone: select a limb of a triangle mesh with one or two strokes, get its 3D "
      "skeleton and region of interest, pose it with target strokes from any view, resolve "
      "the self-intersections, export glTF.";

  error_type = PyErr_NewExceptionWithDoc(
      "sketchbone.Error", "A sketchbone error: `code` is a stable snake_case word, `message` says what to do.",
      PyExc_RuntimeError, nullptr);
  m.add_object("Error", py::handle(error_type));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CodedError& e) {
      py::object error = py::reinterpret_borrow<py::object>(error_type)(e.what());
      error.attr("code") = e.code;
      error.attr("message") = e.what();
      PyErr_SetObject(error_type, error.ptr());
    }
  });

  py::class_<Camera>(m, "Camera", "A pinhole (or orthographic) camera; strokes are its pixels (u right, v down).")
      .def(py::init(&camera_from), py::arg("eye"), py::arg("target"), py::arg("up") = Vector3d(0, 1, 0),
           py::arg("fov_y_deg") = 40.0, py::arg("width") = 1024, py::arg("height") = 768,
           py::arg("ortho_height") = 0.0, py::arg("near_clip") = 0.0)
      .def_readonly("eye", &Camera::eye)
      .def_readonly("target", &Camera::target)
      .def_readonly("up", &Camera::up)
      .def_readonly("fov_y_deg", &Camera::fov_y_deg)
      .def_readonly("ortho_height", &Camera::ortho_height)
      .def_readonly("width", &Camera::width)
      .def_readonly("height", &Camera::height)
      .def_readonly("near_clip", &Camera::near_clip)
      .def(
          "project",
          [](const Camera& c, const Points& points) {
            Pixels pixels(points.rows(), 2);
            for (Eigen::Index i = 0; i < points.rows(); ++i) {
              const auto p = project_to_pixel(c, points.row(i).transpose());
              if (p)
                pixels.row(i) = p->transpose();
              else
                pixels.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
            }
            return pixels;
          },
          py::arg("points"), "World points (n, 3) to pixels (n, 2); NaN behind a perspective camera.")
      .def("__repr__", [](const Camera& c) {
        return "Camera(eye=(" + std::to_string(c.eye.x()) + ", " + std::to_string(c.eye.y()) + ", " +
               std::to_string(c.eye.z()) + "), " + std::to_string(c.width) + "x" + std::to_string(c.height) + ")";
      });

  py::class_<SelectionView>(m, "Selection", "The current chain's selection, as arrays.")
      .def_readonly("plane_points", &SelectionView::plane_points, "(k, 3): a point of each cutting plane")
      .def_readonly("plane_normals", &SelectionView::plane_normals, "(k, 3): each plane's unit normal")
      .def_readonly("cuts", &SelectionView::cuts, "each cut's polygon, (m, 3)")
      .def_readonly("cuts_closed", &SelectionView::cuts_closed)
      .def_readonly("skeleton", &SelectionView::skeleton, "(k, 3): the cut centres, first to last")
      .def_readonly("joints", &SelectionView::joints, "(j, 3): the rig's joints at rest, root first")
      .def_readonly("roi", &SelectionView::roi, "the region of interest's vertex indices, ascending")
      .def_readonly("interpretation", &SelectionView::interpretation)
      .def_readonly("interpretations", &SelectionView::interpretations)
      .def_readonly("warnings", &SelectionView::warnings)
      .def_readonly("report", &SelectionView::report, "the report's selection, as `sketchbone run` writes it");

  py::class_<PySession>(m, "Session",
                        "A mesh, a camera and a history of selections and poses, with undo and redo.")
      .def_static("open", &PySession::open, py::arg("path") = "", py::kw_only(), py::arg("builtin") = "",
                  py::arg("faces") = 20000,
                  "Opens a mesh file (OBJ, OFF, PLY, STL) or a bundled shape (builtin='creature', ...).")
      .def_static("from_arrays", &PySession::from_arrays, py::arg("vertices"), py::arg("faces"),
                  py::arg("name") = "arrays",
                  "A session on a triangle mesh given as vertices (n, 3) and faces (f, 3), checked as a file is.")
      .def_property(
          "camera", [](PySession& s) { return s.read([](const session::Session& x) { return x.camera(); }); },
          [](PySession& s, const Camera& c) { s.run([&](session::Session& x) { return x.set_camera(c); }); })
      .def(
          "select",
          [](PySession& s, const py::object& strokes, const py::kwargs& options) { s.select(strokes, options); },
          py::arg("strokes"),
          "Selects a limb through the camera with one or two strokes (pixel arrays (n, 2)); options as "
          "a session's select step: bones, anchors, method, end_planes, weights, alpha, prune, root_band.")
      .def("choose_chain", [](PySession& s, int k) { s.run([&](session::Session& x) { return x.choose_chain(k); }); })
      .def("choose_interpretation",
           [](PySession& s, int k) { s.run([&](session::Session& x) { return x.choose_interpretation(k); }); })
      .def("deform", &PySession::deform, py::arg("target"), py::arg("skinning") = "dual_quaternion",
           py::arg("resolve") = py::none(),
           "Poses the current chain so that, seen through the camera, its skeleton follows the target stroke.")
      .def(
          "resolve", [](PySession& s, const py::kwargs& options) { s.resolve(options); },
          "Resolves the self-intersections of the current pose; options as a resolve_intersections step.")
      .def("set_auto_resolve", &PySession::set_auto_resolve, py::arg("options"),
           "True, False/None, or a dict of resolve options: whether every later deform resolves.")
      .def("undo", [](PySession& s) { s.run([](session::Session& x) { return x.undo(); }); })
      .def("redo", [](PySession& s) { s.run([](session::Session& x) { return x.redo(); }); })
      .def(
          "key", [](PySession& s, double t) { s.run([&](session::Session& x) { return x.key(t); }); },
          py::arg("time"), "Marks the whole character's pose as a keyframe at this time (seconds).")
      .def(
          "export_gltf",
          [](PySession& s, const std::string& path) {
            s.run([&](session::Session& x) { return x.export_gltf(path); });
          },
          py::arg("path"))
      .def("save_mesh", &PySession::save_mesh, py::arg("path"), "Writes the posed mesh (OBJ, OFF, PLY or STL).")
      .def("save_selection", &PySession::save_selection, py::arg("path"),
           "Writes the selection: NAME.obj (and NAME.ply beside it), or NAME.glb / NAME.gltf.")
      .def_property_readonly("selection", &PySession::selection)
      .def_property_readonly("positions", &PySession::positions, "(n, 3): the mesh as posed now")
      .def_property_readonly("rest_positions", &PySession::rest_positions)
      .def_property_readonly("faces", &PySession::faces)
      .def_property_readonly("deform_report", &PySession::deform_report)
      .def_property_readonly("resolve_report", &PySession::resolve_report)
      .def_property_readonly("chain_count",
                             [](PySession& s) { return s.read([](const session::Session& x) { return x.state().chains.size(); }); })
      .def_property_readonly("current_chain",
                             [](PySession& s) { return s.read([](const session::Session& x) { return x.state().current; }); })
      .def("chain_joints", &PySession::chain_joints, py::arg("chain"), "(j, 3): chain k's joints as posed now")
      .def("chain_parent", &PySession::chain_parent, py::arg("chain"),
           "{'chain', 'bone'} the chain hangs from, or None for the rest of the mesh")
      .def_property_readonly("bones", &PySession::bones,
                             "The skeleton tree's bones, parents first: dicts of name, chain, bone, parent "
                             "(global index, -1 the fixed rest of the mesh), head and tail (rest joints).")
      .def_property_readonly("skin_weights", &PySession::skin_weights,
                             "(n, 1 + bones): each vertex's weights, column 0 the fixed rest of the mesh.")
      .def("bone_motions", &PySession::bone_motions,
           "Each bone's whole motion now: 4x4 matrices taking rest points to posed ones.")
      .def_property_readonly("surface_moves", &PySession::surface_moves,
                             "(n, 3): what resolving moved beyond the skinning, or None.")
      .def_property_readonly("skinning",
                             [](PySession& s) {
                               return s.read([](const session::Session& x) {
                                 return std::string(x.state().skinning == deform::Skinning::kLinear ? "linear"
                                                                                                    : "dual_quaternion");
                               });
                             })
      .def_property_readonly("keyframe_count",
                             [](PySession& s) { return s.read([](const session::Session& x) { return x.keyframes().size(); }); });

  m.def("builtin_shapes", &builtin_shape_names, "The names of the bundled shapes.");
  m.def(
      "check_session",
      [](const std::string& text, const std::string& path) {
        session::ReadFailure failure;
        const auto spec = session::read_session_text(text, path, &failure);
        if (spec.ok()) return;
        const std::string where = failure.pointer.empty() ? "" : " (at " + failure.pointer + ")";
        throw CodedError(spec.error().code, spec.error().message + where);
      },
      py::arg("text"), py::arg("path") = "",
      "Reads a session file's text as `sketchbone run` does, running nothing: raises "
      "sketchbone.Error (malformed_session, the value's JSON pointer in the message) when it "
      "would be refused.");
}
