#include "ricci/flow/targets.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>

#include "ricci/error.hpp"

namespace ricci {
namespace {

constexpr double two_pi = 2 * std::numbers::pi;

CurvatureTargets empty_targets(const SurfaceMesh& mesh) {
  const auto n = static_cast<std::size_t>(mesh.num_vertices());
  return {VertexData<double>(n, 0.0), VertexData<char>(n, 0), VertexData<double>(n, 0.0)};
}

int referenced_vertices(const SurfaceMesh& mesh) {
  int n = 0;
  for (Vertex v : mesh.vertices()) n += !mesh.is_isolated(v);
  return n;
}

void fix_boundary(const SurfaceMesh& mesh, CurvatureTargets& t) {
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) t.fixed[v] = 1;
}

}  // namespace

CurvatureTargets uniform_targets(const SurfaceMesh& mesh) {
  CurvatureTargets t = empty_targets(mesh);
  const double k = two_pi * mesh.euler_characteristic() / referenced_vertices(mesh);
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) t.curvature[v] = k;
  return t;
}

CurvatureTargets flat_targets(const SurfaceMesh& mesh, bool fixed_boundary) {
  CurvatureTargets t = empty_targets(mesh);
  if (fixed_boundary) {
    fix_boundary(mesh, t);
    return t;
  }
  int boundary = 0;
  for (Vertex v : mesh.vertices()) boundary += mesh.is_boundary(v);
  if (boundary == 0) return t;
  const double k = two_pi * mesh.euler_characteristic() / boundary;
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) t.curvature[v] = k;
  return t;
}

CurvatureTargets targets_from_file(const SurfaceMesh& mesh, const std::filesystem::path& path,
                                   bool fixed_boundary) {
  std::ifstream in(path);
  if (!in) throw IOError(fmt::format("{}: cannot open target file", path.string()));
  CurvatureTargets t = empty_targets(mesh);
  std::vector<char> seen(static_cast<std::size_t>(mesh.num_vertices()), 0);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const char* p = line.c_str();
    const char* end = p + line.size();
    auto skip = [&] {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    };
    skip();
    if (p == end) continue;
    long long index = 0;
    double k = 0;
    auto r1 = std::from_chars(p, end, index);
    if (r1.ec != std::errc()) {
      throw FormatError(fmt::format("{}:{}: expected `vertex curvature`", path.string(), number));
    }
    p = r1.ptr;
    skip();
    auto r2 = std::from_chars(p, end, k);
    if (r2.ec != std::errc())
      throw FormatError(
          fmt::format("{}:{}: expected a curvature after the vertex index", path.string(), number));
    p = r2.ptr;
    skip();
    if (p != end)
      throw FormatError(
          fmt::format("{}:{}: unexpected text after the curvature", path.string(), number));
    if (index < 0 || index >= mesh.num_vertices())
      throw FormatError(fmt::format("{}:{}: vertex {} out of range (the mesh has {} vertices)",
                                    path.string(), number, index, mesh.num_vertices()));
    if (!std::isfinite(k))
      throw FormatError(fmt::format("{}:{}: curvature is not finite", path.string(), number));
    if (seen[index]++)
      throw FormatError(fmt::format("{}:{}: vertex {} listed twice", path.string(), number, index));
    t.curvature[Vertex(static_cast<int>(index))] = k;
  }
  if (fixed_boundary) fix_boundary(mesh, t);
  return t;
}

void check_targets(const SurfaceMesh& mesh, const CurvatureTargets& t, Geometry geometry) {
  std::vector<int> too_large;
  double sum = 0;
  bool any_fixed = false;
  for (Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    if (t.fixed[v]) {
      any_fixed = true;
      if (!std::isfinite(t.fixed_u[v]))
        throw InvalidInput(fmt::format("targets: fixed u of vertex {} is not finite", v.idx));
      continue;
    }
    const double limit = mesh.is_boundary(v) ? std::numbers::pi : two_pi;
    if (!(t.curvature[v] < limit) || !std::isfinite(t.curvature[v])) too_large.push_back(v.idx);
    sum += t.curvature[v];
  }
  if (!too_large.empty())
    throw InvalidInput(fmt::format(
        "targets: {} vertices have a target curvature >= 2 pi (interior) or >= pi (boundary), "
        "i.e. a cone angle <= 0: vertices {}",
        too_large.size(), format_indices(too_large)));
  if (any_fixed) return;
  const double gb = two_pi * mesh.euler_characteristic();
  // An area at the rounding level of the sum is zero: no metric (e.g. flat targets on a disk).
  const double min_area = 1e-9 * (1 + std::abs(gb));
  switch (geometry) {
    case Geometry::euclidean:
      // Tight enough that the solver can reach 1e-10 at every vertex: it spreads the excess
      // evenly (ricci_flow.hpp), so the excess over the vertex count must stay far below that.
      if (std::abs(sum - gb) > 1e-11 * (1 + std::abs(gb)) + 1e-13 * referenced_vertices(mesh))
        throw InvalidInput(fmt::format(
            "targets violate Gauss-Bonnet: the target curvatures sum to {:.12g} but a flat metric "
            "needs 2 pi chi = {:.12g} (chi = {})",
            sum, gb, mesh.euler_characteristic()));
      break;
    case Geometry::hyperbolic:
      if (!(sum - gb > min_area))
        throw InvalidInput(fmt::format(
            "targets violate Gauss-Bonnet: a hyperbolic metric has area sum Kbar - 2 pi chi = "
            "{:.12g}, which must be positive (sum Kbar = {:.12g}, chi = {})",
            sum - gb, sum, mesh.euler_characteristic()));
      break;
    case Geometry::spherical:
      if (!(gb - sum > min_area))
        throw InvalidInput(fmt::format(
            "targets violate Gauss-Bonnet: a spherical metric has area 2 pi chi - sum Kbar = "
            "{:.12g}, which must be positive (sum Kbar = {:.12g}, chi = {})",
            gb - sum, sum, mesh.euler_characteristic()));
      break;
  }
}

}  // namespace ricci
