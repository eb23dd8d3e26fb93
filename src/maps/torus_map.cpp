#include "ricci/maps/torus_map.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <Eigen/Dense>
#include <limits>
#include <queue>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/topology/homology.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

Complex to_complex(const Vec2& p) { return {p.x(), p.y()}; }

// SL(2, Z) reduction of the basis (w1, w2) with Im(w2 / w1) > 0.
void reduce_basis(Complex& w1, Complex& w2) {
  for (int it = 0; it < 1000; ++it) {
    const double n = std::round((w2 / w1).real());
    w2 -= n * w1;
    if (std::abs(w2) < std::abs(w1) * (1 - 1e-15)) {
      const Complex t = w1;
      w1 = w2;
      w2 = -t;
    } else {
      break;
    }
  }
}

// Lattice offset (m, n) such that p + m w1 + n w2 is nearest to `target`.
std::array<int, 2> nearest_lift(Complex p, Complex target, Complex w1, Complex w2) {
  const Complex d = target - p;
  // d = x w1 + y w2 with real x, y: solve the 2x2 real system.
  const double det = w1.real() * w2.imag() - w1.imag() * w2.real();
  const double x = (d.real() * w2.imag() - d.imag() * w2.real()) / det;
  const double y = (w1.real() * d.imag() - w1.imag() * d.real()) / det;
  const int m0 = static_cast<int>(std::lround(x)), n0 = static_cast<int>(std::lround(y));
  std::array<int, 2> best{m0, n0};
  double best_d = std::abs(p + double(m0) * w1 + double(n0) * w2 - target);
  for (int dm = -1; dm <= 1; ++dm)
    for (int dn = -1; dn <= 1; ++dn) {
      const double dist =
          std::abs(p + double(m0 + dm) * w1 + double(n0 + dn) * w2 - target);
      if (dist < best_d) {
        best_d = dist;
        best = {m0 + dm, n0 + dn};
      }
    }
  return best;
}

}  // namespace

Complex reduce_modulus(Complex tau) {
  Complex w1 = 1, w2 = tau;
  reduce_basis(w1, w2);
  return w2 / w1;
}

TorusMap map_to_torus(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                      const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 1, 0, std::numeric_limits<int>::max(),
                                "a surface of genus 1 (a torus, possibly with holes)",
                                "map_to_torus");
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  TorusMap map;
  map.target = "torus";
  map.outer_iterations = 1;
  maps_detail::FlowRun run;
  if (loops.empty()) {
    run = maps_detail::flat_flow(mesh, lengths, flat_targets(mesh, false), options, false, {});
    maps_detail::take_flow(map, run);
  } else {
    // Holes: the flow with time-varying boundary curvature that makes every boundary loop a
    // polygon inscribed in a circle, the holes' turning negative (as for circle domains).
    const maps_detail::RoundBoundaries round = maps_detail::round_boundaries(
        mesh, lengths, loops, std::vector<int>(loops.size(), -1), options, 200, "map_to_torus",
        map);
    run = round.flow;
    if (map.status == FlowStatus::converged && run.used_flips) {
      map.status = FlowStatus::solver_failed;
      map.message =
          "map_to_torus: the holed torus needed Delaunay flips; periods with holes are computed "
          "on the input triangulation only (not yet with flips)";
    }
  }
  if (map.status != FlowStatus::converged) {
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  const SurfaceMesh& tri = run.result.triangulation;
  const FlatLayout lay = layout_flat(tri, run.result.lengths);
  auto omega = [&](Halfedge h) {
    return to_complex(lay.corner[tri.corner(tri.next(h))]) - to_complex(lay.corner[tri.corner(h)]);
  };
  // Homology loops: of the torus itself, or with holes of the torus with each hole capped by a
  // cone over its boundary whose edges are too long for any shortest loop (so the loops stay on
  // the surface), and the cut graph restricted to the surface.
  std::vector<std::vector<Halfedge>> loop_paths;
  EdgeData<char> input_cut(static_cast<std::size_t>(mesh.num_edges()), 0);
  if (loops.empty()) {
    const HomologyBasis basis = homology_basis(tri, run.result.lengths);
    loop_paths = basis.loops;
    const HomologyBasis own = homology_basis(mesh, lengths);
    input_cut = own.cut;
  } else {
    TriangleMesh capped;
    capped.positions.assign(positions.begin(), positions.begin() + mesh.num_vertices());
    capped.triangles = mesh.triangles();
    for (const BoundaryLoop& loop : loops) {
      const int c = capped.num_vertices();
      capped.positions.push_back(positions[static_cast<std::size_t>(loop.vertices[0].idx)]);
      for (Halfedge h : loop.halfedges) {
        const Halfedge hb = mesh.is_boundary(h) ? h : SurfaceMesh::twin(h);
        capped.triangles.push_back({mesh.tail(hb).idx, mesh.tip(hb).idx, c});
      }
    }
    const SurfaceMesh cm(capped);
    EdgeData<double> cl = edge_lengths(cm, capped.positions);
    double longest = 0;
    for (double l : lengths.raw()) longest = std::max(longest, l);
    for (Edge e : cm.edges()) {
      const Halfedge h = SurfaceMesh::halfedge(e);
      if (cm.tail(h).idx >= mesh.num_vertices() || cm.tip(h).idx >= mesh.num_vertices())
        cl[e] = 1e6 * longest * static_cast<double>(mesh.num_edges());
    }
    const HomologyBasis basis = homology_basis(cm, cl);
    auto on_mesh = [&](const SurfaceMesh& target, Vertex a, Vertex b) {
      Halfedge found;
      target.for_each_outgoing(a, [&](Halfedge x) {
        if (!found.valid() && target.tip(x) == b) found = x;
      });
      return found;
    };
    for (const auto& loop : basis.loops) {
      std::vector<Halfedge> path;
      for (Halfedge h : loop) {
        if (cm.tail(h).idx >= mesh.num_vertices() || cm.tip(h).idx >= mesh.num_vertices())
          throw SolverError("map_to_torus: a homology loop crosses a hole");
        path.push_back(on_mesh(tri, cm.tail(h), cm.tip(h)));
      }
      loop_paths.push_back(std::move(path));
    }
    for (Edge e : cm.edges())
      if (basis.cut[e]) {
        const Halfedge h = SurfaceMesh::halfedge(e);
        if (cm.tail(h).idx < mesh.num_vertices() && cm.tip(h).idx < mesh.num_vertices()) {
          const Halfedge x = on_mesh(mesh, cm.tail(h), cm.tip(h));
          if (x.valid()) input_cut[SurfaceMesh::edge(x)] = 1;
        }
      }
  }
  if (loop_paths.size() != 2)
    throw SolverError(fmt::format("map_to_torus: {} homology loops for a torus",
                                  loop_paths.size()));
  Complex w1 = integrate<Complex>(loop_paths[0], omega);
  Complex w2 = integrate<Complex>(loop_paths[1], omega);
  if ((w2 / w1).imag() < 0) w2 = -w2;
  map.period1 = w1;
  map.period2 = w2;
  map.tau = w2 / w1;
  reduce_basis(w1, w2);
  map.tau_reduced = w2 / w1;
  map.deck2 = map.tau_reduced;

  // Fundamental domain on the input triangulation.
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  std::vector<Complex> corner(3 * nf);
  map.corner_offset.assign(3 * nf, {0, 0});
  std::vector<char> placed(nf, 0);
  auto developed = [&](Vertex v) { return to_complex(lay.vertex[v]); };
  auto place = [&](Face f, int k, Complex target) {
    const Vertex v = mesh.face_vertices(f)[static_cast<std::size_t>(k)];
    const auto o = nearest_lift(developed(v), target, w1, w2);
    map.corner_offset[3 * f.idx + k] = o;
    corner[3 * f.idx + k] = developed(v) + double(o[0]) * w1 + double(o[1]) * w2;
  };
  // Corner slot of vertex v in face f.
  auto slot = [&](Face f, Vertex v) {
    const auto vs = mesh.face_vertices(f);
    return vs[0] == v ? 0 : vs[1] == v ? 1 : 2;
  };
  std::queue<int> queue;
  {
    const Face f0(0);
    const auto vs = mesh.face_vertices(f0);
    map.corner_offset[0] = {0, 0};
    corner[0] = developed(vs[0]);
    place(f0, 1, corner[0]);
    place(f0, 2, (corner[0] + corner[1]) / 2.0);
    placed[0] = 1;
    queue.push(0);
  }
  while (!queue.empty()) {
    const Face f(queue.front());
    queue.pop();
    const Halfedge h0 = mesh.halfedge(f);
    for (Halfedge h : {h0, mesh.next(h0), mesh.next(mesh.next(h0))}) {
      const Halfedge t = SurfaceMesh::twin(h);
      if (input_cut[SurfaceMesh::edge(h)] || mesh.is_boundary(t)) continue;
      const Face g = mesh.face(t);
      if (placed[g.idx]) continue;
      // The shared edge's corners carry over; the third vertex takes its nearest lift.
      const Vertex a = mesh.tail(h), b = mesh.tip(h);
      const int ka = slot(g, a), kb = slot(g, b), kc = 3 - ka - kb;
      for (auto [kg, v] : {std::pair{ka, a}, std::pair{kb, b}}) {
        map.corner_offset[3 * g.idx + kg] = map.corner_offset[3 * f.idx + slot(f, v)];
        corner[3 * g.idx + kg] = corner[3 * f.idx + slot(f, v)];
      }
      place(g, kc, (corner[3 * g.idx + ka] + corner[3 * g.idx + kb]) / 2.0);
      placed[g.idx] = 1;
      queue.push(g.idx);
    }
  }
  // UV = z / w1: the lattice becomes Z + Z tau_reduced; vertex_uv takes each vertex's first corner.
  map.corner_uv.resize(3 * nf);
  map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
  std::vector<char> seen(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    for (int k = 0; k < 3; ++k) {
      const Complex z = corner[3 * f.idx + k] / w1;
      map.corner_uv[3 * f.idx + k] = Vec2(z.real(), z.imag());
      if (!seen[vs[k].idx]) {
        seen[vs[k].idx] = 1;
        map.vertex_uv[vs[k].idx] = map.corner_uv[3 * f.idx + k];
      }
    }
  }
  // The holes: each loop developed from its first vertex's corner along the 1-form, in UV
  // units, and the circle through it (least squares; the points lie on it to the tolerance).
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const BoundaryLoop& loop = loops[k];
    std::vector<Complex> pts;
    Complex z;
    for (Face f : mesh.faces()) {
      const auto vs = mesh.face_vertices(f);
      for (int j = 0; j < 3; ++j)
        if (vs[static_cast<std::size_t>(j)] == loop.vertices[0] && pts.empty()) {
          const Vec2 c = map.corner_uv[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(j)];
          z = Complex(c.x(), c.y()) * w1;
          pts.push_back(z);
        }
    }
    for (std::size_t i = 0; i + 1 < loop.halfedges.size(); ++i) {
      const Halfedge h = loop.halfedges[i];
      const Halfedge hi = mesh.is_boundary(h) ? SurfaceMesh::twin(h) : h;  // interior side
      Halfedge on_tri;
      tri.for_each_outgoing(mesh.tail(h), [&](Halfedge x) {
        if (!on_tri.valid() && tri.tip(x) == mesh.tip(h) && !tri.is_boundary(x)) on_tri = x;
      });
      (void)hi;
      z += omega(on_tri);
      pts.push_back(z);
    }
    // Kasa fit: minimize sum (|p|^2 + D x + E y + F)^2.
    Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), 3);
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Complex q = pts[i] / w1;
      A(static_cast<Eigen::Index>(i), 0) = q.real();
      A(static_cast<Eigen::Index>(i), 1) = q.imag();
      A(static_cast<Eigen::Index>(i), 2) = 1;
      rhs[static_cast<Eigen::Index>(i)] = -std::norm(q);
    }
    const Eigen::Vector3d sol = A.colPivHouseholderQr().solve(rhs);
    Circle c;
    c.center = Vec2(-sol[0] / 2, -sol[1] / 2);
    c.radius = std::sqrt(std::max(0.0, c.center.squaredNorm() - sol[2]));
    c.boundary = static_cast<int>(k);
    map.holes.push_back(c);
    map.hole_points.push_back({});
    for (const Complex& p : pts) map.hole_points.back().push_back(Vec2((p / w1).real(), (p / w1).imag()));
  }
  map.distortion = maps_detail::input_distortion(mesh, positions, map.corner_uv);
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
