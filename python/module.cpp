// The Python module `ricci` (pybind11): numpy arrays in, numpy arrays and dicts out. Thin: every
// computation is the library's, the map and info documents are app/'s, the same as the CLI's.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "map_job.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace py = pybind11;
using namespace ricci;

namespace {

// JSON -> Python (dicts, lists, numbers, strings, None).
py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    default: return py::none();
  }
}

// (V, F) arrays -> TriangleMesh, with the shapes and dtypes checked.
TriangleMesh to_mesh(const py::array& V, const py::array& F) {
  if (V.ndim() != 2 || V.shape(1) != 3)
    throw py::value_error(fmt::format("V must have shape (n, 3), got {}", py::str(py::tuple(py::cast(std::vector<py::ssize_t>(V.shape(), V.shape() + V.ndim())))).cast<std::string>()));
  if (F.ndim() != 2 || F.shape(1) != 3)
    throw py::value_error(fmt::format("F must have shape (m, 3) (triangles), got {}", py::str(py::tuple(py::cast(std::vector<py::ssize_t>(F.shape(), F.shape() + F.ndim())))).cast<std::string>()));
  if (!py::dtype::of<double>().is(V.dtype()) && V.dtype().kind() != 'f' && V.dtype().kind() != 'i' && V.dtype().kind() != 'u')
    throw py::value_error("V must hold numbers (a float array)");
  if (F.dtype().kind() != 'i' && F.dtype().kind() != 'u')
    throw py::value_error(fmt::format("F must hold integer vertex indices, got dtype {}", py::str(F.dtype()).cast<std::string>()));
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(V);
  const auto f = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(F);
  TriangleMesh m;
  const auto nv = v.shape(0), nf = f.shape(0);
  const double* pv = v.data();
  for (py::ssize_t i = 0; i < nv; ++i) m.positions.emplace_back(pv[3 * i], pv[3 * i + 1], pv[3 * i + 2]);
  const long long* pf = f.data();
  for (py::ssize_t i = 0; i < nf; ++i) {
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      const long long x = pf[3 * i + k];
      if (x < 0 || x >= nv)
        throw py::value_error(fmt::format("F[{}] refers to vertex {}, outside [0, {})", i, x, nv));
      t[static_cast<std::size_t>(k)] = static_cast<int>(x);
    }
    m.triangles.push_back(t);
  }
  return m;
}

py::array_t<double> vec2_array(const std::vector<Vec2>& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{2}});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i) {
    r(static_cast<py::ssize_t>(i), 0) = p[i].x();
    r(static_cast<py::ssize_t>(i), 1) = p[i].y();
  }
  return a;
}

py::tuple mesh_arrays(const TriangleMesh& m) {
  py::array_t<double> V({static_cast<py::ssize_t>(m.positions.size()), py::ssize_t{3}});
  py::array_t<long long> F({static_cast<py::ssize_t>(m.triangles.size()), py::ssize_t{3}});
  auto v = V.mutable_unchecked<2>();
  auto f = F.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) v(static_cast<py::ssize_t>(i), k) = m.positions[i][k];
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) f(static_cast<py::ssize_t>(i), k) = m.triangles[i][static_cast<std::size_t>(k)];
  return py::make_tuple(V, F);
}

template <class T>
py::array_t<double> data_array(const std::vector<T>& x) {
  py::array_t<double> a(static_cast<py::ssize_t>(x.size()));
  auto r = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < x.size(); ++i) r(static_cast<py::ssize_t>(i)) = static_cast<double>(x[i]);
  return a;
}

// A Python callable as the library's progress callback: called with a dict {phase, step,
// max_error, step_length, flips}, the GIL taken for the call (the flows run without it).
std::function<void(const FlowProgress&)> progress_callback(const py::object& fn) {
  if (fn.is_none()) return {};
  if (!PyCallable_Check(fn.ptr())) throw py::type_error("progress must be callable");
  return [fn](const FlowProgress& p) {
    py::gil_scoped_acquire gil;
    py::dict d;
    d["phase"] = p.phase;
    d["step"] = p.iteration;
    d["max_error"] = p.max_error;
    d["step_length"] = p.step;
    d["flips"] = p.flips;
    fn(d);
  };
}

py::dict conformal_map(const py::array& V, const py::array& F, const std::string& to, const py::kwargs& kw) {
  const TriangleMesh mesh = to_mesh(V, F);
  app::MapArgs a;
  a.to = to;
  a.silent = true;
  py::object progress_fn = py::none();
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    const py::handle value = item.second;
    if (key == "center") a.center = value.cast<int>();
    else if (key == "boundary_vertex") a.boundary_vertex = value.cast<int>();
    else if (key == "outer") a.outer = value.cast<int>();
    else if (key == "corners") {
      const auto c = value.cast<std::vector<int>>();
      a.corners = fmt::format("{}", fmt::join(c, ","));
    } else if (key == "disk_method") {
      a.disk_method = value.cast<std::string>();
      if (a.disk_method != "punctured" && a.disk_method != "inscribed")
        throw py::value_error(fmt::format("disk_method must be 'punctured' or 'inscribed', not '{}'", a.disk_method));
    } else if (key == "sphere_method") {
      a.sphere_method = value.cast<std::string>();
      if (a.sphere_method != "punctured" && a.sphere_method != "spherical")
        throw py::value_error(fmt::format(
            "sphere_method must be 'punctured' or 'spherical', not '{}'", a.sphere_method));
    } else if (key == "cones")
      a.cones = value.cast<std::string>();
    else if (key == "copies") a.copies = value.cast<int>();
    else if (key == "tol") a.tol = value.cast<double>();
    else if (key == "max_iter") a.max_iter = value.cast<int>();
    else if (key == "flips") a.no_flips = !value.cast<bool>();
    else if (key == "progress") progress_fn = py::reinterpret_borrow<py::object>(value);
    else
      throw py::type_error(fmt::format(
          "conformal_map: unknown option '{}' (center, boundary_vertex, outer, corners, "
          "disk_method, sphere_method, cones, copies, tol, max_iter, flips, progress)",
          key));
  }
  if (!(a.tol > 0)) throw py::value_error(fmt::format("tol must be positive, not {}", a.tol));
  if (a.copies < 0 || a.copies > 64) throw py::value_error(fmt::format("copies must be in [0, 64], not {}", a.copies));
  if (a.max_iter < 1) throw py::value_error(fmt::format("max_iter must be at least 1, not {}", a.max_iter));
  app::MapOutcome out;
  {
    py::gil_scoped_release release;
    out = app::compute_map(mesh, a, progress_callback(progress_fn));
  }
  py::dict d;
  d["status"] = out.status;
  d["converged"] = out.converged;
  d["clean"] = out.clean;
  d["report"] = to_python(out.report);
  d["corner_uv"] = vec2_array(out.map.corner_uv);
  d["vertex_uv"] = vec2_array(out.map.vertex_uv);
  if (out.domain) d["domain"] = mesh_arrays(*out.domain);
  d["face_qc"] = data_array(out.map.distortion.face_qc);
  return d;
}

CurvatureTargets targets_of(const SurfaceMesh& mesh, const py::object& target, bool fixed_boundary) {
  CurvatureTargets targets;
  if (py::isinstance<py::str>(target)) {
    const std::string t = target.cast<std::string>();
    if (t == "uniform") {
      if (fixed_boundary) throw py::value_error("target 'uniform' has no boundary to fix");
      targets = uniform_targets(mesh);
    } else if (t == "flat") {
      targets = flat_targets(mesh, fixed_boundary);
    } else {
      throw py::value_error(fmt::format("target must be 'uniform', 'flat' or an array of curvatures, not '{}'", t));
    }
  } else {
    const auto k = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(target);
    if (!k || k.ndim() != 1 || k.shape(0) != mesh.num_vertices())
      throw py::value_error(fmt::format("target curvatures must have shape ({},)", mesh.num_vertices()));
    targets = flat_targets(mesh, fixed_boundary);  // fixed_boundary: u = 0 on the boundary
    for (int v = 0; v < mesh.num_vertices(); ++v) targets.curvature[Vertex(v)] = k.data()[v];
  }
  return targets;
}

py::dict flow_result(const FlowResult& r, const CurvatureTargets& targets) {
  py::dict d;
  d["status"] = std::string(to_string(r.status));
  d["message"] = r.message;
  d["u"] = data_array(r.u.raw());
  d["curvature"] = data_array(r.curvature.raw());
  d["target_curvature"] = data_array(targets.curvature.raw());
  d["lengths"] = data_array(r.lengths.raw());
  py::array_t<long long> edges({static_cast<py::ssize_t>(r.triangulation.num_edges()), py::ssize_t{2}});
  auto e = edges.mutable_unchecked<2>();
  for (Edge x : r.triangulation.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(x);
    e(x.idx, 0) = r.triangulation.tail(h).idx;
    e(x.idx, 1) = r.triangulation.tip(h).idx;
  }
  d["edges"] = edges;
  d["max_curvature_error"] = r.max_curvature_error;
  d["gauss_bonnet_error"] = r.gauss_bonnet_error;
  d["area"] = r.area;
  d["newton_iterations"] = r.newton_iterations;
  d["factorizations"] = r.factorizations;
  d["cg_iterations"] = r.krylov_iterations;
  d["precision"] = r.precision;
  d["flips"] = r.flips;
  d["residual_history"] = r.residual_history;
  d["relative_u"] = data_array(r.relative_u.raw());
  return d;
}

// A mesh, its metric and a scheme, kept for repeated solves: each solve starts from the previous
// one's conformal factors (FlowOptions::initial_u), so nearby targets take few Newton steps.
class FlowSolver {
 public:
  FlowSolver(const py::array& V, const py::array& F, const std::string& scheme, const std::string& geometry)
      : input_(to_mesh(V, F)) {
    mesh_ = manifold_mesh(input_, "ricci.FlowSolver");
    lengths_ = edge_lengths(mesh_, input_.positions);
    scheme_ = scheme_from_string(scheme);
    geometry_ = geometry_from_string(geometry);
  }
  py::dict solve(const py::object& target, bool fixed_boundary, double tol, int max_iter, bool flips, bool warm,
                 const py::object& progress) {
    const CurvatureTargets targets = targets_of(mesh_, target, fixed_boundary);
    FlowOptions o;
    o.progress = progress_callback(progress);
    o.tolerance = tol;
    o.max_iterations = max_iter;
    o.delaunay_flips = flips;
    if (warm) o.initial_u = last_u_;
    FlowResult r;
    {
      py::gil_scoped_release release;
      try {
        r = ricci_flow(mesh_, app::flow_start_lengths(mesh_, lengths_, geometry_, targets), geometry_,
                       scheme_, targets, o);
      } catch (const InvalidInput&) {
        // A warm start valid for another setting (e.g. after flips) may be no metric here.
        if (o.initial_u.empty()) throw;
        o.initial_u.clear();
        r = ricci_flow(mesh_, app::flow_start_lengths(mesh_, lengths_, geometry_, targets), geometry_,
                       scheme_, targets, o);
      }
    }
    if (r.status == FlowStatus::converged) last_u_ = r.relative_u.raw();
    return flow_result(r, targets);
  }
  int num_vertices() const { return mesh_.num_vertices(); }

 private:
  TriangleMesh input_;
  SurfaceMesh mesh_;
  EdgeData<double> lengths_;
  Scheme scheme_ = Scheme::yamabe;
  Geometry geometry_ = Geometry::euclidean;
  std::vector<double> last_u_;
};

py::dict flow(const py::array& V, const py::array& F, const std::string& scheme, const std::string& geometry,
              const py::object& target, bool fixed_boundary, double tol, int max_iter, bool flips,
              const py::object& progress) {
  FlowSolver solver(V, F, scheme, geometry);
  return solver.solve(target, fixed_boundary, tol, max_iter, flips, false, progress);
}

}  // namespace

PYBIND11_MODULE(_ricci, m) {
  m.doc() = "Ricci: discrete surface Ricci flow and conformal maps of triangle meshes";
  // Library errors as Python exceptions of matching classes (InvalidInput is a ValueError,
  // IOError an OSError), all under ricci.Error.
  static py::exception<Error> error(m, "Error");
  // Two bases each (a tuple is what PyErr_NewException takes): ricci.Error and the builtin.
  static py::object invalid_bases = py::make_tuple(error, py::handle(PyExc_ValueError));
  static py::exception<InvalidInput> invalid(m, "InvalidInput", invalid_bases);
  static py::exception<TopologyError> topology(m, "TopologyError", invalid.ptr());
  static py::object io_bases = py::make_tuple(error, py::handle(PyExc_OSError));
  static py::exception<IOError> io(m, "IOError", io_bases);
  static py::exception<FormatError> format(m, "FormatError", io.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FormatError& e) {
      PyErr_SetString(format.ptr(), e.what());
    } catch (const IOError& e) {
      PyErr_SetString(io.ptr(), e.what());
    } catch (const TopologyError& e) {
      PyErr_SetString(topology.ptr(), e.what());
    } catch (const InvalidInput& e) {
      PyErr_SetString(invalid.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.def("read_mesh", [](const std::string& path) { return mesh_arrays(read_mesh(path).mesh); },
        py::arg("path"), "Reads OBJ/OFF/PLY/STL: (V float64 (n, 3), F int64 (m, 3)).");
  m.def("write_mesh",
        [](const std::string& path, const py::array& V, const py::array& F, const py::object& corner_uv) {
          const TriangleMesh mesh = to_mesh(V, F);
          std::vector<Vec2> uv;
          if (!corner_uv.is_none()) {
            const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(corner_uv);
            if (!a || a.ndim() != 2 || a.shape(1) != 2 || a.shape(0) != 3 * static_cast<py::ssize_t>(mesh.triangles.size()))
              throw py::value_error(fmt::format("corner_uv must have shape ({}, 2): 3 per face", 3 * mesh.triangles.size()));
            for (py::ssize_t i = 0; i < a.shape(0); ++i) uv.emplace_back(a.data()[2 * i], a.data()[2 * i + 1]);
          }
          WriteOptions w;
          w.corner_uvs = uv;
          write_mesh(path, mesh, w);
        },
        py::arg("path"), py::arg("V"), py::arg("F"), py::arg("corner_uv") = py::none(),
        "Writes the mesh (OBJ with per-corner texture coordinates when corner_uv is given), atomically.");
  m.def("info",
        [](const py::array& V, const py::array& F) {
          const TriangleMesh mesh = to_mesh(V, F);
          return to_python(app::info_json(summarize_topology(mesh), validate_mesh(mesh)));
        },
        py::arg("V"), py::arg("F"), "Topology and defects, as `ricci info --json`.");
  m.def("flow", &flow, py::arg("V"), py::arg("F"), py::arg("scheme") = "yamabe",
        py::arg("geometry") = "euclidean", py::arg("target") = py::str("uniform"),
        py::arg("fixed_boundary") = false, py::arg("tol") = 1e-10, py::arg("max_iter") = 100,
        py::arg("flips") = true, py::arg("progress") = py::none(),
        "Discrete Ricci flow (Newton) to the target curvature: 'uniform', 'flat' or one value per "
        "vertex. Returns u, curvature, lengths per edge of the final triangulation (edges), status.");
  py::class_<FlowSolver>(m, "FlowSolver",
                         "A mesh with its metric and a scheme for repeated flows: solve() starts "
                         "from the previous converged solve's conformal factors.")
      .def(py::init<const py::array&, const py::array&, const std::string&, const std::string&>(),
           py::arg("V"), py::arg("F"), py::arg("scheme") = "yamabe", py::arg("geometry") = "euclidean")
      .def("solve", &FlowSolver::solve, py::arg("target") = py::str("uniform"),
           py::arg("fixed_boundary") = false, py::arg("tol") = 1e-10, py::arg("max_iter") = 100,
           py::arg("flips") = true, py::arg("warm") = true, py::arg("progress") = py::none(),
           "Flows to the target ('uniform', 'flat' or one curvature per vertex); as ricci.flow.")
      .def_property_readonly("num_vertices", &FlowSolver::num_vertices);
  m.def("conformal_map", &conformal_map, py::arg("V"), py::arg("F"), py::arg("to") = "auto",
        "Conformal map onto a canonical domain, as `ricci map`: {'status', 'report' (the --report "
        "document), 'corner_uv' (3 per face), 'vertex_uv', 'face_qc', 'domain' (V, F) when the "
        "target has its own domain mesh}. Options: center, boundary_vertex, outer, corners, "
        "disk_method, sphere_method, cones (a file), copies, tol, max_iter, flips.");
}
