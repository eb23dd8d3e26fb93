#include "ricci/maps/torus_map.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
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
  maps_detail::require_topology(mesh, 1, 0, 0, "a closed surface of genus 1 (a torus)", "map_to_torus");
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  TorusMap map;
  map.target = "torus";
  map.outer_iterations = 1;
  const maps_detail::FlowRun run =
      maps_detail::flat_flow(mesh, lengths, flat_targets(mesh, false), options, false, {});
  maps_detail::take_flow(map, run);
  if (map.status != FlowStatus::converged) {
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  const SurfaceMesh& tri = run.result.triangulation;
  const FlatLayout lay = layout_flat(tri, run.result.lengths);
  auto omega = [&](Halfedge h) {
    return to_complex(lay.corner[tri.corner(tri.next(h))]) - to_complex(lay.corner[tri.corner(h)]);
  };
  const HomologyBasis basis = homology_basis(tri, run.result.lengths);
  if (basis.loops.size() != 2)
    throw SolverError(fmt::format("map_to_torus: {} homology loops for a torus",
                                  basis.loops.size()));
  Complex w1 = integrate<Complex>(basis.loops[0], omega);
  Complex w2 = integrate<Complex>(basis.loops[1], omega);
  if ((w2 / w1).imag() < 0) w2 = -w2;
  map.period1 = w1;
  map.period2 = w2;
  map.tau = w2 / w1;
  reduce_basis(w1, w2);
  map.tau_reduced = w2 / w1;
  map.deck2 = map.tau_reduced;

  // Fundamental domain on the input triangulation.
  const HomologyBasis cut = homology_basis(mesh, lengths);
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
      if (cut.cut[SurfaceMesh::edge(h)] || mesh.is_boundary(t)) continue;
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
  map.distortion = maps_detail::input_distortion(mesh, positions, map.corner_uv);
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
