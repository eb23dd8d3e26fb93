// cgal_param: CGAL's parameterizations of a disk, as a baseline for bench_map.
//
// SPDX-License-Identifier: GPL-3.0-or-later
// This file is GPL-3.0-or-later, not MIT like the rest of Ricci, because it uses CGAL's
// Surface_mesh_parameterization package (GPL-3.0+). It is built only for benchmarking (only when
// CMake finds CGAL) and is never linked into the ricci library, the CLI or the Python module;
// bench_map runs it as a separate program.
//
//   cgal_param --method dcm|lscm IN.off|IN.obj OUT.obj
//
// dcm:  Discrete_conformal_map_parameterizer_3 with its defaults (circular border by arc length,
//       BiCGSTAB with incomplete LUT).
// lscm: LSCM_parameterizer_3 with its defaults (free border, two pinned vertices, SimplicialLDLT).
// The mesh must be a topological disk (one boundary loop, Euler characteristic 1). OUT.obj has the
// input's vertices (`v`, in input order), one `vt` per vertex, and `f a/a b/b c/c` in input face
// order. Prints the seconds of reading, solving and writing on stdout. Exits 1 with a message when
// reading fails or CGAL reports an error, 2 on bad arguments.
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>
#include <CGAL/boost/graph/IO/OBJ.h>
#include <CGAL/boost/graph/IO/OFF.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = Mesh::Vertex_index;
using HalfedgeIndex = Mesh::Halfedge_index;
namespace SMP = CGAL::Surface_mesh_parameterization;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

// Surface_mesh's own readers add vertices and faces in file order, without repairing anything,
// so vertex and face indices are the file's.
bool read(const std::string& path, Mesh& mesh) {
  if (ends_with(path, ".off")) return CGAL::IO::read_OFF(path, mesh);
  if (ends_with(path, ".obj")) return CGAL::IO::read_OBJ(path, mesh);
  return false;
}

int border_loops(const Mesh& mesh) {
  std::vector<bool> seen(mesh.number_of_halfedges(), false);
  int loops = 0;
  for (HalfedgeIndex h : mesh.halfedges()) {
    if (!mesh.is_border(h) || seen[h.idx()]) continue;
    ++loops;
    for (HalfedgeIndex g : CGAL::halfedges_around_face(h, mesh)) seen[g.idx()] = true;
  }
  return loops;
}

template <class UVMap>
bool write(const std::string& path, const Mesh& mesh, const UVMap& uv) {
  std::ofstream out(path);
  if (!out) return false;
  out.precision(17);
  out << "# cgal_param\n";
  for (VertexIndex v : mesh.vertices()) {
    const Kernel::Point_3& p = mesh.point(v);
    out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  for (VertexIndex v : mesh.vertices()) out << "vt " << uv[v].x() << ' ' << uv[v].y() << '\n';
  for (Mesh::Face_index f : mesh.faces()) {
    out << 'f';
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const auto k = static_cast<unsigned long>(v.idx()) + 1;
      out << ' ' << k << '/' << k;
    }
    out << '\n';
  }
  return static_cast<bool>(out.flush());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 || std::strcmp(argv[1], "--method") != 0 ||
      (std::strcmp(argv[2], "dcm") != 0 && std::strcmp(argv[2], "lscm") != 0)) {
    std::fprintf(stderr, "usage: cgal_param --method dcm|lscm IN.off|IN.obj OUT.obj\n");
    return 2;
  }
  const std::string method = argv[2], in = argv[3], out = argv[4];

  auto start = Clock::now();
  Mesh mesh;
  if (!read(in, mesh) || mesh.is_empty()) {
    std::fprintf(stderr, "cgal_param: cannot read %s as a triangle mesh (.off or .obj)\n",
                 in.c_str());
    return 1;
  }
  if (!CGAL::is_triangle_mesh(mesh)) {
    std::fprintf(stderr, "cgal_param: %s has faces that are not triangles\n", in.c_str());
    return 1;
  }
  const double read_s = since(start);

  start = Clock::now();
  const HalfedgeIndex border = CGAL::Polygon_mesh_processing::longest_border(mesh).first;
  // CGAL does not check that the mesh is a disk (it maps an annulus without a word), so check
  // here: one boundary loop and Euler characteristic 1.
  const long chi = static_cast<long>(mesh.number_of_vertices()) -
                   static_cast<long>(mesh.number_of_edges()) +
                   static_cast<long>(mesh.number_of_faces());
  if (border == Mesh::null_halfedge() || chi != 1 || border_loops(mesh) != 1) {
    std::fprintf(stderr, "cgal_param: %s is not a topological disk (%d boundary loops, chi %ld)\n",
                 in.c_str(), border_loops(mesh), chi);
    return 1;
  }
  auto uv =
      mesh.add_property_map<VertexIndex, Kernel::Point_2>("v:uv", Kernel::Point_2(0, 0)).first;
  SMP::Error_code err = SMP::OK;
  if (method == "dcm")
    err = SMP::parameterize(mesh, SMP::Discrete_conformal_map_parameterizer_3<Mesh>(), border, uv);
  else
    err = SMP::parameterize(mesh, SMP::LSCM_parameterizer_3<Mesh>(), border, uv);
  const double solve_s = since(start);
  if (err != SMP::OK) {
    std::fprintf(stderr, "cgal_param: %s on %s: CGAL error %d: %s\n", method.c_str(), in.c_str(),
                 static_cast<int>(err), SMP::get_error_message(err));
    return 1;
  }
  for (VertexIndex v : mesh.vertices()) {
    if (!std::isfinite(uv[v].x()) || !std::isfinite(uv[v].y())) {
      std::fprintf(stderr, "cgal_param: %s on %s: non-finite UV at vertex %u\n", method.c_str(),
                   in.c_str(), static_cast<unsigned>(v.idx()));
      return 1;
    }
  }

  start = Clock::now();
  if (!write(out, mesh, uv)) {
    std::fprintf(stderr, "cgal_param: cannot write %s\n", out.c_str());
    return 1;
  }
  std::printf("read_seconds %.6f\nsolve_seconds %.6f\nwrite_seconds %.6f\n", read_s, solve_s,
              since(start));
  return 0;
}
