#include "ricci/flow/delaunay_flips.hpp"

#include <algorithm>
#include <cmath>

namespace ricci {
namespace {

// Lambda-length of edge e: sqrt(Q) (= l in E2, sinh(l/2) in H2 for vertex scaling).
double lambda_length(const SurfaceMesh& mesh, const ConformalStructure& cs,
                     const VertexData<double>& u, Edge e) {
  const Halfedge h = SurfaceMesh::halfedge(e);
  return std::sqrt(2 * cs.eta[e] * std::exp(u[mesh.tail(h)] + u[mesh.tip(h)]));
}

double length_of_lambda(Geometry g, double L) {
  return g == Geometry::euclidean ? L : 2 * std::asinh(L);
}

bool should_flip(const SurfaceMesh& mesh, const ConformalStructure& cs, const VertexData<double>& u,
                 Edge e) {
  const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
  if (mesh.is_boundary(h) || mesh.is_boundary(t) || mesh.face(h) == mesh.face(t)) return false;
  const Halfedge a1 = mesh.next(h), a2 = mesh.next(a1), b1 = mesh.next(t), b2 = mesh.next(b1);
  const double e0 = lambda_length(mesh, cs, u, e);
  const double jk = lambda_length(mesh, cs, u, SurfaceMesh::edge(a1));
  const double ki = lambda_length(mesh, cs, u, SurfaceMesh::edge(a2));
  const double il = lambda_length(mesh, cs, u, SurfaceMesh::edge(b1));
  const double lj = lambda_length(mesh, cs, u, SurfaceMesh::edge(b2));
  if (cs.geometry == Geometry::euclidean) {
    const double c1 = (jk * jk + ki * ki - e0 * e0) / (jk * ki);
    const double c2 = (il * il + lj * lj - e0 * e0) / (il * lj);
    return c1 + c2 < -1e-12;
  }
  const double l_e = length_of_lambda(cs.geometry, e0);
  const Lengths3 f1 = {l_e, length_of_lambda(cs.geometry, ki), length_of_lambda(cs.geometry, jk)};
  const Lengths3 f2 = {l_e, length_of_lambda(cs.geometry, lj), length_of_lambda(cs.geometry, il)};
  // f1: corner 0 at k (opposite e), corner 1 at j (opposite ki), corner 2 at i (opposite jk).
  if (!is_valid_triangle(cs.geometry, f1) || !is_valid_triangle(cs.geometry, f2)) return false;
  const Angles3 t1 = triangle_angles(cs.geometry, f1), t2 = triangle_angles(cs.geometry, f2);
  return t1[0] + t2[0] > t1[1] + t1[2] + t2[1] + t2[2] + 1e-12;
}

}  // namespace

bool supports_delaunay_flips(const ConformalStructure& cs) {
  if (cs.geometry == Geometry::spherical) return false;
  return std::all_of(cs.eps.raw().begin(), cs.eps.raw().end(), [](int e) { return e == 0; });
}

FlipResult make_delaunay(SurfaceMesh& mesh, ConformalStructure& cs, const VertexData<double>& u,
                         int max_flips) {
  FlipResult result;
  if (!supports_delaunay_flips(cs)) return result;
  std::vector<int> queue;
  std::vector<char> queued(static_cast<std::size_t>(mesh.num_edges()), 1);
  queue.reserve(static_cast<std::size_t>(mesh.num_edges()));
  for (Edge e : mesh.edges()) queue.push_back(e.idx);
  while (!queue.empty()) {
    const Edge e(queue.back());
    queue.pop_back();
    queued[e.idx] = 0;
    if (!should_flip(mesh, cs, u, e)) continue;
    if (result.flips >= max_flips) {
      result.complete = false;
      break;
    }
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Halfedge a1 = mesh.next(h), a2 = mesh.next(a1), b1 = mesh.next(t), b2 = mesh.next(b1);
    const Edge around[4] = {SurfaceMesh::edge(a1), SurfaceMesh::edge(a2), SurfaceMesh::edge(b1),
                            SurfaceMesh::edge(b2)};
    const double L_new =
        (lambda_length(mesh, cs, u, around[2]) * lambda_length(mesh, cs, u, around[0]) +
         lambda_length(mesh, cs, u, around[3]) * lambda_length(mesh, cs, u, around[1])) /
        lambda_length(mesh, cs, u, e);
    if (!mesh.flip(e)) continue;
    const Halfedge hn = SurfaceMesh::halfedge(e);
    cs.eta[e] = L_new * L_new / (2 * std::exp(u[mesh.tail(hn)] + u[mesh.tip(hn)]));
    ++result.flips;
    for (Edge x : around) {
      if (!queued[x.idx]) {
        queued[x.idx] = 1;
        queue.push_back(x.idx);
      }
    }
  }
  return result;
}

}  // namespace ricci
