#include "ricci/mesh/validate.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cfloat>
#include <numeric>
#include <tuple>

#include "edge_table.hpp"
#include "ricci/error.hpp"

namespace ricci {
namespace {

std::string format_pairs(const std::vector<std::array<int, 2>>& pairs) {
  std::string out;
  const std::size_t shown = std::min<std::size_t>(pairs.size(), 10);
  for (std::size_t i = 0; i < shown; ++i)
    out += fmt::format("{}({},{})", i ? ", " : "", pairs[i][0], pairs[i][1]);
  if (pairs.size() > shown) out += fmt::format(" (and {} more)", pairs.size() - shown);
  return out;
}

bool zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double lmax2 =
      std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return (b - a).cross(c - a).norm() <= 16 * DBL_EPSILON * lmax2;
}

}  // namespace

ValidationReport validate_mesh(const TriangleMesh& mesh) {
  ValidationReport r;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const auto& F = mesh.triangles;
  const auto& P = mesh.positions;

  // Four independent checks, run side by side; each writes its own fields of r.
  auto faces_and_components = [&] {
    std::vector<char> referenced(static_cast<std::size_t>(nv), 0);
    for (int f = 0; f < nf; ++f) {
      const Triangle& t = F[f];
      if (std::any_of(t.begin(), t.end(), [nv](int v) { return v < 0 || v >= nv; })) {
        r.invalid_faces.push_back(f);
        continue;
      }
      for (int v : t) referenced[v] = 1;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        r.repeated_vertex_faces.push_back(f);
      }
    }
    for (int v = 0; v < nv; ++v)
      if (!referenced[v]) r.unreferenced_vertices.push_back(v);
    r.degenerate_faces = degenerate_faces(mesh);
    detail::UnionFind uf(nv);
    for (const Triangle& t : F)
      if (std::all_of(t.begin(), t.end(), [nv](int v) { return v >= 0 && v < nv; })) {
        uf.unite(t[0], t[1]);
        uf.unite(t[1], t[2]);
      }
    for (int v = 0; v < nv; ++v) r.components += referenced[v] && uf.find(v) == v;
  };

  auto edges_and_orientation = [&] {
    const detail::EdgeTable table = detail::build_edge_table(nv, F);
    for (int e = 0; e < table.num_edges(); ++e) {
      const auto sides = table.sides_of(e);
      if (sides.size() > 2)
        r.nonmanifold_edges.push_back(table.edges[e]);
      else if (sides.size() == 2 &&
               detail::side_tail(F, sides[0]) == detail::side_tail(F, sides[1]))
        r.misoriented_edges.push_back(table.edges[e]);
    }
    const std::vector<int> fan = detail::corner_fans(F, table);
    std::vector<int> fans_at(static_cast<std::size_t>(nv), 0);
    for (int c = 0; c < 3 * nf; ++c)
      if (fan[c] == c) ++fans_at[F[c / 3][c % 3]];
    for (int v = 0; v < nv; ++v)
      if (fans_at[v] > 1) r.nonmanifold_vertices.push_back(v);
    const detail::Orientation orientation = detail::orient_consistently(F, table);
    r.orientable = std::all_of(orientation.orientable.begin(), orientation.orientable.end(),
                               [](char o) { return o != 0; });
  };

  // Duplicate faces: equal sorted vertex triples, all but the first of each group. Sorted as
  // plain records (no indirection), in parallel.
  auto duplicate_faces = [&] {
    struct FaceKey {
      int a, b, c, f;
      bool operator<(const FaceKey& o) const {
        return std::tie(a, b, c, f) < std::tie(o.a, o.b, o.c, o.f);
      }
      bool same(const FaceKey& o) const { return std::tie(a, b, c) == std::tie(o.a, o.b, o.c); }
    };
    std::vector<FaceKey> keys(static_cast<std::size_t>(nf));
    for (int f = 0; f < nf; ++f) {
      Triangle t = F[f];
      std::sort(t.begin(), t.end());
      keys[static_cast<std::size_t>(f)] = {t[0], t[1], t[2], f};
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    for (std::size_t i = 1; i < keys.size(); ++i)
      if (keys[i].same(keys[i - 1])) r.duplicate_faces.push_back(keys[i].f);
    std::sort(r.duplicate_faces.begin(), r.duplicate_faces.end());
  };

  // Duplicate vertices: equal positions (0.0 == -0.0), all but the lowest index of each group.
  auto duplicate_vertices = [&] {
    struct VertexKey {
      double x, y, z;
      int v;
      bool operator<(const VertexKey& o) const {
        return std::tie(x, y, z, v) < std::tie(o.x, o.y, o.z, o.v);
      }
      bool same(const VertexKey& o) const { return std::tie(x, y, z) == std::tie(o.x, o.y, o.z); }
    };
    std::vector<VertexKey> vkeys(static_cast<std::size_t>(nv));
    for (int v = 0; v < nv; ++v)
      vkeys[static_cast<std::size_t>(v)] = {P[v][0], P[v][1], P[v][2], v};
    tbb::parallel_sort(vkeys.begin(), vkeys.end());
    for (std::size_t i = 1; i < vkeys.size(); ++i)
      if (vkeys[i].same(vkeys[i - 1])) r.duplicate_vertices.push_back(vkeys[i].v);
    std::sort(r.duplicate_vertices.begin(), r.duplicate_vertices.end());
  };

  tbb::parallel_invoke(faces_and_components, edges_and_orientation, duplicate_faces,
                       duplicate_vertices);
  return r;
}

bool ValidationReport::is_manifold() const {
  return invalid_faces.empty() && repeated_vertex_faces.empty() && nonmanifold_edges.empty() &&
         nonmanifold_vertices.empty();
}

bool ValidationReport::is_oriented_manifold() const {
  return is_manifold() && misoriented_edges.empty() && degenerate_faces.empty();
}

std::vector<std::string> ValidationReport::describe() const {
  std::vector<std::string> out;
  auto faces = [&](const std::vector<int>& list, std::string_view what) {
    if (!list.empty())
      out.push_back(fmt::format("{} {}: {}", list.size(), what, format_indices(list)));
  };
  faces(invalid_faces, "faces with a vertex index out of range, faces");
  faces(repeated_vertex_faces, "faces that repeat a vertex, faces");
  if (!nonmanifold_edges.empty())
    out.push_back(fmt::format("{} non-manifold edges (more than two faces), as vertex pairs: {}",
                              nonmanifold_edges.size(), format_pairs(nonmanifold_edges)));
  faces(nonmanifold_vertices,
        "non-manifold vertices (faces around them form several fans), vertices");
  if (!misoriented_edges.empty())
    out.push_back(
        fmt::format("{} edges where two faces disagree on orientation, as vertex pairs: {}{}",
                    misoriented_edges.size(), format_pairs(misoriented_edges),
                    orientable ? "" : " (the surface is not orientable)"));
  faces(degenerate_faces, "zero-area faces, faces");
  faces(duplicate_faces, "duplicate faces (same vertices as an earlier face), faces");
  faces(duplicate_vertices, "duplicate vertices (same position as an earlier vertex), vertices");
  faces(unreferenced_vertices, "unreferenced vertices, vertices");
  return out;
}

void require_manifold(const ValidationReport& report, std::string_view algorithm) {
  if (report.is_oriented_manifold()) return;
  std::string msg =
      fmt::format("{}: the mesh is not an oriented manifold with non-degenerate faces:", algorithm);
  ValidationReport blocking = report;  // only the defects that stop the algorithm
  blocking.duplicate_faces.clear();
  blocking.duplicate_vertices.clear();
  blocking.unreferenced_vertices.clear();
  for (const std::string& line : blocking.describe()) msg += "\n  " + line;
  const bool fixable = !report.repeated_vertex_faces.empty() || !report.degenerate_faces.empty() ||
                       !report.nonmanifold_vertices.empty() ||
                       (!report.misoriented_edges.empty() && report.orientable);
  if (fixable) msg += "\n  `ricci repair IN OUT` fixes what has an unambiguous fix";
  throw TopologyError(msg);
}

std::vector<int> degenerate_faces(const TriangleMesh& mesh) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  std::vector<char> zero(static_cast<std::size_t>(nf), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 8192), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      const Triangle& t = mesh.triangles[f];
      if (detail::face_is_proper(t, nv))
        zero[f] = zero_area(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    }
  });
  std::vector<int> out;
  for (int f = 0; f < nf; ++f)
    if (zero[f]) out.push_back(f);
  return out;
}

SurfaceMesh manifold_mesh(const TriangleMesh& mesh, std::string_view algorithm) {
  if (degenerate_faces(mesh).empty()) {
    try {
      return SurfaceMesh(mesh);
    } catch (const TopologyError&) {  // the validation below names every defect
    }
  }
  require_manifold(validate_mesh(mesh), algorithm);
  return SurfaceMesh(mesh);  // the validation found nothing: the construction's refusal stands
}

}  // namespace ricci
