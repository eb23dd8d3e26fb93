#include "ricci/layout/untangle.hpp"

#include <fmt/format.h>

#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "ricci/error.hpp"
#include "ricci/geometry/planar.hpp"

namespace ricci {
namespace {

std::vector<int> flipped_faces(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  std::vector<int> out;
  for (Face f : mesh.faces()) {
    const auto v = mesh.face_vertices(f);
    if (!(signed_area2(uv[v[0].idx], uv[v[1].idx], uv[v[2].idx]) > 0)) out.push_back(f.idx);
  }
  return out;
}

// tan(theta / 2) of the angle at o between directions to p and q: |a x b| / (|a| |b| + a . b),
// which stays accurate for small angles; large (not infinite) near pi.
double tan_half_angle(const Vec2& o, const Vec2& p, const Vec2& q) {
  const Vec2 a = p - o, b = q - o;
  const double cross = std::abs(a.x() * b.y() - a.y() * b.x());
  const double den = a.norm() * b.norm() + a.dot(b);
  if (!(den > 1e-300)) return 1e150;
  return cross / den;
}

std::vector<int> reflect_ears(const SurfaceMesh& mesh, std::vector<Vec2>& uv,
                              const std::vector<char>& pinned, const std::vector<int>& flipped) {
  std::vector<int> tips;
  for (int fi : flipped) {
    const auto v = mesh.face_vertices(Face(fi));
    if (!pinned[v[0].idx] || !pinned[v[1].idx] || !pinned[v[2].idx]) continue;
    for (int k = 0; k < 3; ++k) {
      const Vertex b = v[k];
      // An ear tip has its two boundary edges only, and lies on a hole.
      if (mesh.degree(b) != 2 || pinned[b.idx] != 2) continue;
      const Vec2 a = uv[v[(k + 2) % 3].idx], c = uv[v[(k + 1) % 3].idx];
      const Vec2 d = c - a;
      const double dd = d.squaredNorm();
      if (!(dd > 0)) break;
      const Vec2 foot = a + d * ((uv[b.idx] - a).dot(d) / dd);
      uv[b.idx] = 2 * foot - uv[b.idx];
      tips.push_back(b.idx);
      break;
    }
  }
  return tips;
}

}  // namespace

UntangleResult untangle(const SurfaceMesh& mesh, std::vector<Vec2>& uv,
                        const std::vector<char>& pinned) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (uv.size() != nv || pinned.size() != nv)
    throw InvalidInput(fmt::format("untangle: {} positions and {} pinned flags for {} vertices",
                                   uv.size(), pinned.size(), nv));
  UntangleResult r;
  std::vector<int> flipped = flipped_faces(mesh, uv);
  r.flipped_before = r.flipped_after = static_cast<int>(flipped.size());
  if (flipped.empty()) return r;
  r.ear_tips = reflect_ears(mesh, uv, pinned, flipped);
  if (!r.ear_tips.empty()) {
    flipped = flipped_faces(mesh, uv);
    r.flipped_after = static_cast<int>(flipped.size());
    if (flipped.empty()) return r;
  }

  // Mean value weights of the drawing as it is, per halfedge h = (i -> j): the weight of j in
  // the combination for i.
  std::vector<double> weight(static_cast<std::size_t>(mesh.num_halfedges()), 0.0);
  for (Halfedge h : mesh.halfedges()) {
    const Vertex i = mesh.tail(h), j = mesh.tip(h);
    const Halfedge o = SurfaceMesh::twin(h);
    double t = 0;
    if (!mesh.is_boundary(h))
      t += tan_half_angle(uv[i.idx], uv[j.idx], uv[mesh.tip(mesh.next(h)).idx]);
    if (!mesh.is_boundary(o))
      t += tan_half_angle(uv[i.idx], uv[j.idx], uv[mesh.tail(mesh.prev(o)).idx]);
    weight[h.idx] = std::max(t, 1e-12) / std::max((uv[j.idx] - uv[i.idx]).norm(), 1e-300);
  }

  const std::vector<Vec2> start = uv;
  std::vector<Vec2> best = uv;
  int free_total = 0;
  for (Vertex v : mesh.vertices())
    if (!pinned[v.idx] && !mesh.is_isolated(v)) ++free_total;
  for (int rings = 1;; rings *= 2) {
    // The region: free vertices within `rings` rings of a flipped face's vertices.
    std::vector<int> depth(nv, -1), frontier;
    for (int fi : flipped)
      for (Vertex v : mesh.face_vertices(Face(fi)))
        if (depth[v.idx] < 0) {
          depth[v.idx] = 0;
          frontier.push_back(v.idx);
        }
    for (int d = 1; d <= rings && !frontier.empty(); ++d) {
      std::vector<int> next;
      for (int v : frontier)
        mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
          const int w = mesh.tip(h).idx;
          if (depth[w] < 0) {
            depth[w] = d;
            next.push_back(w);
          }
        });
      frontier = std::move(next);
    }
    std::vector<int> row(nv, -1);
    int n = 0;
    for (Vertex v : mesh.vertices())
      if (depth[v.idx] >= 0 && !pinned[v.idx] && !mesh.is_isolated(v)) row[v.idx] = n++;
    if (n == 0) break;
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n, 2);
    for (Vertex v : mesh.vertices()) {
      const int i = row[v.idx];
      if (i < 0) continue;
      double diag = 0;
      mesh.for_each_outgoing(v, [&](Halfedge h) {
        const double w = weight[h.idx];
        const int j = mesh.tip(h).idx;
        diag += w;
        if (row[j] >= 0)
          triplets.emplace_back(i, row[j], -w);
        else
          rhs.row(i) += w * start[j].transpose();
      });
      triplets.emplace_back(i, i, diag);
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(A);
    if (lu.info() != Eigen::Success) break;
    const Eigen::MatrixX2d x = lu.solve(rhs);
    uv = start;
    bool finite = true;
    for (Vertex v : mesh.vertices())
      if (row[v.idx] >= 0) {
        uv[v.idx] = Vec2(x(row[v.idx], 0), x(row[v.idx], 1));
        finite = finite && std::isfinite(uv[v.idx].x()) && std::isfinite(uv[v.idx].y());
      }
    if (!finite) break;
    const std::vector<int> now = flipped_faces(mesh, uv);
    if (static_cast<int>(now.size()) < r.flipped_after) {  // keep the best drawing seen
      best = uv;
      r.flipped_after = static_cast<int>(now.size());
      r.rings = rings;
      r.moved_vertices = n;
    }
    if (now.empty() || n >= free_total) break;
  }
  uv = std::move(best);
  return r;
}

}  // namespace ricci
