#include "ricci/maps/sphere_map.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/layout/sphere_layout.hpp"
#include "ricci/layout/untangle.hpp"

namespace ricci {
namespace {

using maps_detail::FlowRun;
using maps_detail::take_flow;

// The default pole: the vertex with the largest score min(s, d) (the first such), in the metric
// `lengths`. s: the smallest corner angle of its star, whose faces become the outside of the
// link's image. d: the smallest Delaunay margin pi - a - b over its link edges, a the angle at the
// pole in the star, b the angle across the edge outside it. The punctured flow holds the link's
// edges: where the sphere's Delaunay triangulation would flip one (a margin near 0, as where the
// pole and a square of a flat grid are cocircular), the triangle across it degenerates and the
// flow stalls with flips (on a cube of 4 x 4 grids, 66 of its 98 vertices as poles did). The
// corner angles are computed once, in parallel.
int default_pole(const SurfaceMesh& mesh, const EdgeData<double>& lengths) {
  std::vector<double> angle(static_cast<std::size_t>(mesh.num_corners()));
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const Halfedge h[3] = {mesh.halfedge(Face(idx)),
                                               mesh.next(mesh.halfedge(Face(idx))),
                                               mesh.next(mesh.next(mesh.halfedge(Face(idx))))};
                        // The corner at the tail of h[k] is opposite the edge of h[k + 1].
                        const Angles3 t = triangle_angles(
                            Geometry::euclidean,
                            {lengths[SurfaceMesh::edge(h[1])], lengths[SurfaceMesh::edge(h[2])],
                             lengths[SurfaceMesh::edge(h[0])]});
                        for (int k = 0; k < 3; ++k)
                          angle[static_cast<std::size_t>(mesh.corner(h[k]).idx)] = t[k];
                      }
                    });
  std::vector<double> score(static_cast<std::size_t>(mesh.num_vertices()), -1.0);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.num_vertices()), [&](const tbb::blocked_range<int>& r) {
        for (int idx = r.begin(); idx != r.end(); ++idx) {
          if (mesh.is_isolated(Vertex(idx))) continue;
          double a = std::numbers::pi;
          mesh.for_each_outgoing(Vertex(idx), [&](Halfedge h) {
            if (mesh.is_boundary(h)) return;
            const Halfedge link = mesh.next(h), back = mesh.next(link);
            for (Halfedge c : {h, link, back})
              a = std::min(a, angle[static_cast<std::size_t>(mesh.corner(c).idx)]);
            const Halfedge across = SurfaceMesh::twin(link);
            if (mesh.is_boundary(across)) return;
            const Halfedge opposite = mesh.next(mesh.next(across));  // from the far corner
            a = std::min(a, std::numbers::pi - angle[static_cast<std::size_t>(mesh.corner(h).idx)] -
                                angle[static_cast<std::size_t>(mesh.corner(opposite).idx)]);
          });
          score[static_cast<std::size_t>(idx)] = a;
        }
      });
  int pole = -1;
  double best = -std::numeric_limits<double>::infinity();
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && score[v.idx] > best) {
      best = score[v.idx];
      pole = v.idx;
    }
  return pole;
}

// A spherical metric in the discrete conformal class of the flat metric `euclidean`: arcs
// 2 asin(s l / 2), i.e. chords s l, with s making the Euclidean area 4 pi (halved until every face
// is a valid spherical triangle). Chords that are a vertex scaling of the flat metric keep its
// class; arcs equal to the scaled lengths (initial_lengths) would not, off by about l^3 / 24 per
// edge, which on a coarse mesh is visible in the distortion.
EdgeData<double> chordal_start(const SurfaceMesh& mesh, const EdgeData<double>& euclidean) {
  auto face_lengths = [&](const EdgeData<double>& l, Face f) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    return Lengths3{l[SurfaceMesh::edge(h0)], l[SurfaceMesh::edge(h1)], l[SurfaceMesh::edge(h2)]};
  };
  double area = 0;
  for (Face f : mesh.faces())
    area += triangle_area(Geometry::euclidean, face_lengths(euclidean, f));
  double s = std::sqrt(4 * std::numbers::pi / area);
  EdgeData<double> arcs(euclidean.size(), 0.0);
  for (int halvings = 0; halvings < 60; ++halvings, s /= 2) {
    for (Edge e : mesh.edges()) arcs[e] = 2 * std::asin(std::min(1.0, s * euclidean[e] / 2));
    bool valid = true;
    for (Face f : mesh.faces())
      valid = valid && is_valid_triangle(Geometry::spherical, face_lengths(arcs, f));
    if (valid) break;
  }
  return arcs;
}

// The spherical flow on the input triangulation: the vertex images of its metric, or empty.
// Its E2 start is run here rather than inside ricci_flow, which would fall back to flowing the
// input metric in S2 when the start fails: on a triangulation where the E2 uniformization is
// blocked the spherical flow is too, and its steps are the expensive ones.
std::vector<Vec3> spherical_flow_images(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                        const SphereMapOptions& options, SphereMap& map) {
  FlowOptions fo;
  fo.tolerance = options.tolerance;
  fo.progress = options.progress;
  fo.delaunay_flips = false;
  fo.phase = "S2, exact";
  fo.spherical_start = false;
  // A flow that can reach its target on this triangulation does so in a few steps of length 1 or
  // 1/2 (every shared mesh that does: at least 1/2); one blocked by the triangle inequality crawls
  // at ever shorter steps, each paying for many trial metrics, and is better handed to the
  // fallback at once: no step shorter than 1/64, at most 30 steps.
  fo.max_iterations = std::min(options.max_iterations, 30);
  fo.max_line_search = 6;
  FlowRun run;
  // The E2 uniformization is only the spherical flow's start, which begins about 5e-2 off
  // whatever its accuracy (the metric changes geometry): 1e-6 is enough, and saves its last
  // Newton steps.
  FlowOptions start = fo;
  start.tolerance = std::max(fo.tolerance, 1e-6);
  run.result =
      ricci_flow(mesh, lengths, Geometry::euclidean, Scheme::yamabe, uniform_targets(mesh), start);
  take_flow(map, run);
  if (map.status != FlowStatus::converged) return {};
  const CurvatureTargets targets = flat_targets(mesh, false);  // 0 at every vertex
  run.result = ricci_flow(mesh, chordal_start(mesh, run.result.lengths), Geometry::spherical,
                          Scheme::yamabe, targets, fo);
  take_flow(map, run);
  if (map.status != FlowStatus::converged) return {};
  const SphereLayout layout = layout_spherical(mesh, run.result.lengths);
  map.layout_mismatch = layout.max_mismatch;
  return layout.vertex.raw();
}

// The warm start of the punctured-plane flow: the inversion about the pole p. The map
// x -> p + (x - p) / |x - p|^2 takes the ends of an edge ij to points at distance
// l_ij / (r_i r_j), r_i = |x_i - p|, which is a vertex scaling of the input metric by
// u_i = -2 log r_i (Luo's discrete conformality; Springborn-Schroder-Pinkall, "Conformal
// equivalence of triangle meshes", 2008, sec. 2). It sends a round sphere through p onto a plane,
// so the disk without p's star starts nearly flat where the surface is nearly round, and an
// inscribed convex polyhedron starts at its solution. Scaled by e^{2m} (m: the mean of log r over
// p's link, the fixed u of the link then being 0).
EdgeData<double> inverted_lengths(const SurfaceMesh& disk, std::span<const Vec3> positions,
                                  const Vec3& pole, double m) {
  EdgeData<double> l(static_cast<std::size_t>(disk.num_edges()), 0.0);
  const double scale = std::exp(2 * m);
  tbb::parallel_for(tbb::blocked_range<int>(0, disk.num_edges()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const Halfedge h = SurfaceMesh::halfedge(Edge(idx));
                        const Vec3& a = positions[disk.tail(h).idx];
                        const Vec3& b = positions[disk.tip(h).idx];
                        l[Edge(idx)] =
                            (a - b).norm() / (a - pole).norm() * (scale / (b - pole).norm());
                      }
                    });
  return l;
}

// Whether the inverted lengths `l` spoil a face of `disk`: a face whose circumcircle passes near
// the pole (cocircular points, as on a flat grid) comes out nearly degenerate, and the flow is
// better started from the input. Spoiled: not a triangle, or keeping less than a tenth of its
// shape quality 4 sqrt(3) A / (a^2 + b^2 + c^2) and ending below 0.1.
bool inversion_spoils(const SurfaceMesh& disk, std::span<const Vec3> positions,
                      const EdgeData<double>& l) {
  auto quality = [](const Lengths3& t) {
    const double area = triangle_area(Geometry::euclidean, t);
    return 4 * std::sqrt(3.0) * area / (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  };
  std::atomic<bool> spoiled = false;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, disk.num_faces()), [&](const tbb::blocked_range<int>& r) {
        for (int idx = r.begin(); idx != r.end(); ++idx) {
          if (spoiled.load(std::memory_order_relaxed)) return;
          const Halfedge h0 = disk.halfedge(Face(idx)), h1 = disk.next(h0), h2 = disk.next(h1);
          const Lengths3 inv = {l[SurfaceMesh::edge(h0)], l[SurfaceMesh::edge(h1)],
                                l[SurfaceMesh::edge(h2)]};
          if (!std::isfinite(inv[0] + inv[1] + inv[2]) ||
              !is_valid_triangle(Geometry::euclidean, inv)) {
            spoiled = true;
            return;
          }
          const double q = quality(inv);
          if (q >= 0.1) continue;
          const Vec3& a = positions[disk.tail(h0).idx];
          const Vec3& b = positions[disk.tail(h1).idx];
          const Vec3& c = positions[disk.tail(h2).idx];
          if (!(q >= 0.1 * quality({(b - a).norm(), (c - b).norm(), (a - c).norm()}))) {
            spoiled = true;
            return;
          }
        }
      });
  return spoiled;
}

// A mesh lent for the punctured flow: taken apart while the flow runs, and built again from its
// face list, which the punctured mesh (without_faces, kept faces in order) and the pole's star
// hold. Only a mesh as constructed is lent (SurfaceMesh::as_constructed): it comes back handle
// for handle. restore() rebuilds it; the destructor does when an exception leaves early.
class MeshLoan {
 public:
  MeshLoan(SurfaceMesh& lent, const SurfaceMesh& punctured, std::span<const char> removed)
      : lent_(lent), punctured_(punctured), num_vertices_(lent.num_vertices()) {
    for (Face f : lent.faces())
      if (removed[static_cast<std::size_t>(f.idx)]) {
        const auto vs = lent.face_vertices(f);
        removed_.push_back({f.idx, Triangle{vs[0].idx, vs[1].idx, vs[2].idx}});
      }
    lent_ = SurfaceMesh();
  }
  MeshLoan(const MeshLoan&) = delete;
  MeshLoan& operator=(const MeshLoan&) = delete;
  ~MeshLoan() {
    try {
      restore();
    } catch (...) {  // out of memory while unwinding: the mesh stays empty
    }
  }
  void restore() {
    if (restored_) return;
    std::vector<Triangle> kept = punctured_.triangles();
    std::vector<Triangle> faces;
    faces.reserve(kept.size() + removed_.size());
    std::size_t next_kept = 0, next_removed = 0;
    while (next_kept < kept.size() || next_removed < removed_.size()) {
      if (next_removed < removed_.size() &&
          removed_[next_removed].first == static_cast<int>(faces.size()))
        faces.push_back(removed_[next_removed++].second);
      else
        faces.push_back(kept[next_kept++]);
    }
    std::vector<Triangle>().swap(kept);
    lent_ = SurfaceMesh(num_vertices_, faces);
    restored_ = true;
  }

 private:
  SurfaceMesh& lent_;
  const SurfaceMesh& punctured_;
  int num_vertices_;
  std::vector<std::pair<int, Triangle>> removed_;  // face index, its vertices
  bool restored_ = false;
};

// The punctured-plane method: the vertex images, or empty if its flow did not converge. With
// use_flips the flow goes to Ptolemy flips at once (maps_detail::flat_flow).
// `lengths` (the input's) are freed before the flow, as is the disk's face list: 24 bytes per
// face less at the flow's peak. `lent`: `mesh` itself, or null; when given, the mesh is taken
// apart during the flow (MeshLoan: 45 bytes per face less at its peak).
std::vector<Vec3> punctured_plane_images(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                         EdgeData<double> lengths, const SphereMapOptions& options,
                                         bool use_flips, SphereMap& map, SurfaceMesh* lent) {
  int pole = options.pole;
  if (pole < -1)
    throw InvalidInput(
        fmt::format("map_to_sphere: the pole must be a vertex (or -1: chosen), not {}", pole));
  if (pole < 0) pole = default_pole(mesh, lengths);
  if (pole >= mesh.num_vertices() || mesh.is_isolated(Vertex(pole)))
    throw InvalidInput(
        fmt::format("map_to_sphere: the pole must be a vertex with faces; vertex {} is not", pole));
  map.pole = pole;
  std::vector<char> star(static_cast<std::size_t>(mesh.num_faces()), 0);
  mesh.for_each_outgoing(Vertex(pole), [&](Halfedge h) { star[mesh.face(h).idx] = 1; });
  const SurfaceMesh disk = mesh.without_faces(star);
  // The link's u is fixed: -2 log l_pa relative to the input (less the mean, which only scales
  // the plane), which is 0 relative to the inversion below.
  CurvatureTargets targets = flat_targets(disk, true);
  std::vector<int> link;
  std::vector<double> log_length;
  mesh.for_each_outgoing(Vertex(pole), [&](Halfedge h) {
    link.push_back(mesh.tip(h).idx);
    log_length.push_back(std::log(lengths[SurfaceMesh::edge(h)]));
  });
  double mean_log = 0;
  for (double x : log_length) mean_log += x / static_cast<double>(link.size());
  lengths = EdgeData<double>();
  std::optional<MeshLoan> loan;
  if (lent && lent->as_constructed()) loan.emplace(*lent, disk, star);
  std::vector<char>().swap(star);
  // The flow starts from the inversion about the pole where that is a good start, else from the
  // input (then the link's fixed u is the inversion's, -2 (log l_pa - m)).
  EdgeData<double> inverted = inverted_lengths(disk, positions, positions[pole], mean_log);
  const bool invert = !inversion_spoils(disk, positions, inverted);
  if (!invert) inverted = EdgeData<double>();
  map.inverted_start = invert;
  for (std::size_t k = 0; k < link.size(); ++k)
    targets.fixed_u[Vertex(link[k])] = invert ? 0.0 : -2 * (log_length[k] - mean_log);
  // On the input triangulation, a flow whose steps stay below 1/4 twice running is taken as
  // blocked (on the shared scans that need flips it crawls at 1/8 to 1/512; where the exact
  // solution exists, steps are 1/2 or 1): flips at once. Four steps running before: ricci batch
  // over the shared meshes made the same choice of flips on every sphere, 2 steps fewer.
  const FlowRun run = maps_detail::flat_flow(
      disk,
      [&] {
        if (inverted.size() != 0) return std::exchange(inverted, EdgeData<double>());
        return invert ? inverted_lengths(disk, positions, positions[pole], mean_log)
                      : edge_lengths(disk, positions);
      },
      targets, options, use_flips, {}, 0.25);
  if (loan) loan->restore();  // `mesh` is whole again
  take_flow(map, run);
  if (map.status != FlowStatus::converged) return {};
  const FlatLayout layout = layout_flat(run.result.triangulation, run.result.lengths);
  // Into the unit circle about the mean of the link (inside it when the link comes out convex,
  // as it does for the Delaunay solution: then the faces around the pole are positive too).
  Vec2 center = Vec2::Zero();
  for (int a : link) center += layout.vertex[Vertex(a)] / static_cast<double>(link.size());
  double radius = 0;
  for (int a : link) radius = std::max(radius, (layout.vertex[Vertex(a)] - center).norm());
  map.layout_mismatch = layout.max_mismatch / radius;
  std::vector<Vec3> images(static_cast<std::size_t>(mesh.num_vertices()), Vec3::Zero());
  for (Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    if (v.idx == pole) {
      images[v.idx] = Vec3(0, 0, 1);
      continue;
    }
    // Inverse stereographic projection from N, with y reversed so that counter-clockwise planar
    // faces are counter-clockwise seen from outside the sphere.
    const Vec2 z = (layout.vertex[v] - center) / radius;
    const double r2 = z.squaredNorm();
    images[v.idx] = Vec3(2 * z.x(), -2 * z.y(), r2 - 1) / (1 + r2);
  }
  return images;
}

// Vertex weights: a third of the input area of each face at the vertex.
std::vector<double> vertex_weights(const SurfaceMesh& mesh, std::span<const Vec3> positions) {
  std::vector<double> third(static_cast<std::size_t>(mesh.num_faces()));
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const auto vs = mesh.face_vertices(Face(idx));
                        third[static_cast<std::size_t>(idx)] =
                            (positions[vs[1].idx] - positions[vs[0].idx])
                                .cross(positions[vs[2].idx] - positions[vs[0].idx])
                                .norm() /
                            6;
                      }
                    });
  std::vector<double> w(static_cast<std::size_t>(mesh.num_vertices()), 0.0);
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_vertices()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx)
                        if (!mesh.is_isolated(Vertex(idx)))
                          mesh.for_each_outgoing(Vertex(idx), [&](Halfedge h) {
                            if (!mesh.is_boundary(h))
                              w[static_cast<std::size_t>(idx)] +=
                                  third[static_cast<std::size_t>(mesh.face(h).idx)];
                          });
                    });
  return w;
}

// The chord triangle's normal . its centroid (times 3): positive when it points outward. From
// edge vectors: det(x0, x1, x2) of three nearly parallel unit vectors would cancel.
double orientation(const SurfaceMesh& mesh, const std::vector<Vec3>& x, Face f) {
  const auto vs = mesh.face_vertices(f);
  const Vec3 &p0 = x[vs[0].idx], &p1 = x[vs[1].idx], &p2 = x[vs[2].idx];
  return (p1 - p0).cross(p2 - p0).dot(p0 + p1 + p2);
}

// Repairs chord triangles that point inward (straight drawing after flips). Around each, the faces
// within k rings (k = 1, 2, 4, 8) whose vertices lie within 60 degrees of it are projected
// centrally onto the tangent plane there (gnomonic projection: chords become segments, and a
// chord triangle's orientation is its planar orientation) and untangled there with the patch
// boundary pinned (layout/untangle.hpp); the moved vertices are projected back. Returns the
// number of vertices moved.
int untangle_on_sphere(const SurfaceMesh& mesh, std::vector<Vec3>& x) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  int moved = 0;
  for (Face f : mesh.faces()) {
    if (orientation(mesh, x, f) > 0) continue;
    const auto fv = mesh.face_vertices(f);
    const Vec3 sum = x[fv[0].idx] + x[fv[1].idx] + x[fv[2].idx];
    if (!(sum.norm() > 0)) continue;
    const Vec3 n = sum.normalized();
    const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    for (int rings = 1; rings <= 8 && orientation(mesh, x, f) <= 0; rings *= 2) {
      std::vector<int> depth(nv, -1), frontier;
      for (Vertex v : fv) {
        depth[v.idx] = 0;
        frontier.push_back(v.idx);
      }
      for (int d = 1; d <= rings; ++d) {
        std::vector<int> next;
        for (int v : frontier)
          mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
            const int w = mesh.tip(h).idx;
            if (depth[w] < 0 && x[w].dot(n) > 0.5) {
              depth[w] = d;
              next.push_back(w);
            }
          });
        frontier = std::move(next);
      }
      std::vector<Triangle> patch;  // the faces with three vertices in the region
      for (std::size_t v = 0; v < nv; ++v) {
        if (depth[v] < 0) continue;
        mesh.for_each_outgoing(Vertex(static_cast<int>(v)), [&](Halfedge h) {
          const auto gv = mesh.face_vertices(mesh.face(h));
          if (gv[0].idx == static_cast<int>(v) &&  // once per face: from its first vertex
              depth[gv[1].idx] >= 0 && depth[gv[2].idx] >= 0)
            patch.push_back({gv[0].idx, gv[1].idx, gv[2].idx});
        });
      }
      std::optional<SurfaceMesh> sub;
      try {
        sub.emplace(mesh.num_vertices(), patch);
      } catch (const TopologyError&) {
        break;  // the neighbourhood pinches at a vertex: no disk to untangle in
      }
      std::vector<Vec2> uv(nv, Vec2::Zero());
      std::vector<char> pinned(nv, 1);
      for (Vertex v : sub->vertices()) {
        if (sub->is_isolated(v)) continue;
        const Vec3 g = x[v.idx] / x[v.idx].dot(n);
        uv[v.idx] = Vec2(g.dot(e1), g.dot(e2));
        pinned[v.idx] = sub->is_boundary(v) ? 1 : 0;
      }
      const UntangleResult r = untangle(*sub, uv, pinned);
      if (r.flipped_after >= r.flipped_before) continue;
      for (Vertex v : sub->vertices())
        if (!pinned[v.idx]) x[v.idx] = (n + uv[v.idx].x() * e1 + uv[v.idx].y() * e2).normalized();
      moved += r.moved_vertices;
    }
  }
  return moved;
}

// Rotates the image so that the centre of its largest chordal face is the north pole, with that
// face's first vertex at azimuth 0.
void canonical_rotation(const SurfaceMesh& mesh, std::vector<Vec3>& x) {
  double largest = -1;
  Face best;
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    const double a = (x[vs[1].idx] - x[vs[0].idx]).cross(x[vs[2].idx] - x[vs[0].idx]).norm();
    if (a > largest) {
      largest = a;
      best = f;
    }
  }
  if (!best.valid()) return;
  const auto vs = mesh.face_vertices(best);
  const Vec3 pole = (x[vs[0].idx] + x[vs[1].idx] + x[vs[2].idx]).normalized();
  const Vec3 q = x[vs[0].idx];
  Vec3 e1 = q - q.dot(pole) * pole;
  if (!(e1.norm() > 0)) e1 = pole.unitOrthogonal();
  e1.normalize();
  Eigen::Matrix3d R;
  R.row(0) = e1.transpose();
  R.row(1) = pole.cross(e1).transpose();
  R.row(2) = pole.transpose();
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) x[v.idx] = R * x[v.idx];
}

// Stereographic projection from the north pole, (x, -y) / (1 - z) so that faces counter-clockwise
// seen from outside stay counter-clockwise in the plane; without cancellation near the pole.
Vec2 stereographic(const Vec3& x) {
  const double r2 = x.x() * x.x() + x.y() * x.y();
  const double one_minus_z = x.z() > 0 ? r2 / (1 + x.z()) : 1 - x.z();
  return Vec2(x.x(), -x.y()) / one_minus_z;
}

// Distortion of the chordal image: each image triangle laid flat in its own plane, reversed when
// its normal points inward.
Distortion chordal_distortion(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                              const std::vector<Vec3>& x) {
  std::vector<Vec2> flat(3 * static_cast<std::size_t>(mesh.num_faces()), Vec2::Zero());
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const Face f(idx);
                        const auto vs = mesh.face_vertices(f);
                        const Vec3 e1 = x[vs[1].idx] - x[vs[0].idx],
                                   e2 = x[vs[2].idx] - x[vs[0].idx];
                        const double len = e1.norm();
                        if (!(len > 0)) continue;  // a degenerate image: zero area, counted so
                        const double side = orientation(mesh, x, f) > 0 ? 1.0 : -1.0;
                        const std::size_t k = 3 * static_cast<std::size_t>(idx);
                        flat[k + 1] = Vec2(len, 0);
                        flat[k + 2] = Vec2(e2.dot(e1) / len, side * e1.cross(e2).norm() / len);
                      }
                    });
  return maps_detail::input_distortion(mesh, positions, flat);
}

}  // namespace

const char* to_string(SphereMethod m) {
  switch (m) {
    case SphereMethod::spherical_flow:
      return "spherical_flow";
    case SphereMethod::punctured_plane:
      return "punctured_plane";
  }
  return "?";
}

MobiusCentering center_mobius(std::span<Vec3> points, std::span<const double> weights,
                              double tolerance, int max_iterations) {
  if (points.size() != weights.size())
    throw InvalidInput(
        fmt::format("center_mobius: {} weights for {} points", weights.size(), points.size()));
  double total = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      throw InvalidInput(fmt::format("center_mobius: weight {} is {}", i, weights[i]));
    total += weights[i];
  }
  if (!(total > 0)) throw InvalidInput("center_mobius: the weights sum to zero");
  MobiusCentering out;
  // The weighted first and second moments, summed in chunks whose split does not depend on the
  // thread count (so neither do the bits).
  struct Moments {
    Vec3 c = Vec3::Zero();
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  };
  const auto n = static_cast<std::ptrdiff_t>(points.size());
  for (;;) {
    const Moments sum = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::ptrdiff_t>(0, n, 4096), Moments{},
        [&](const tbb::blocked_range<std::ptrdiff_t>& r, Moments acc) {
          for (std::ptrdiff_t i = r.begin(); i != r.end(); ++i) {
            if (weights[i] == 0) continue;
            acc.c += weights[i] * points[i];
            acc.M += weights[i] * points[i] * points[i].transpose();
          }
          return acc;
        },
        [](Moments a, const Moments& b) {
          a.c += b.c;
          a.M += b.M;
          return a;
        });
    Vec3 c = sum.c;
    const Eigen::Matrix3d& M = sum.M;
    c /= total;
    out.centroid = c;
    out.converged = c.norm() < tolerance;
    if (out.converged || out.iterations >= max_iterations) return out;
    const Eigen::Matrix3d D = 2 * (Eigen::Matrix3d::Identity() - M / total);
    Vec3 a = D.ldlt().solve(c);
    if (!a.allFinite()) a = c;  // D singular: every point on one great circle
    if (a.norm() > 0.5) a *= 0.5 / a.norm();
    const double scale = 1 - a.squaredNorm();
    tbb::parallel_for(tbb::blocked_range<std::ptrdiff_t>(0, n),
                      [&](const tbb::blocked_range<std::ptrdiff_t>& r) {
                        for (std::ptrdiff_t i = r.begin(); i != r.end(); ++i) {
                          Vec3& p = points[i];
                          if (p.isZero()) continue;  // an unreferenced vertex: not on the sphere
                          const Vec3 d = p - a;
                          p = (scale * d / d.squaredNorm() - a).normalized();
                        }
                      });
    ++out.iterations;
  }
}

namespace {

// map_to_sphere; `lent`: `mesh` itself, lent to the punctured flow, or null.
SphereMap sphere_map(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                     const SphereMapOptions& options, SurfaceMesh* lent) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 0, 0, 0, "a closed surface of genus 0 (a topological sphere)",
                                "map_to_sphere");
  EdgeData<double> lengths = edge_lengths(mesh, positions);
  SphereMap map;
  map.target = "sphere";
  map.outer_iterations = 1;
  std::vector<Vec3> x;
  const bool fallback = options.method == SphereMethod::spherical_flow;
  if (fallback) x = spherical_flow_images(mesh, lengths, options, map);
  if (x.empty()) {
    map.method = SphereMethod::punctured_plane;
    const std::string first = map.message;
    // Where the spherical flow is blocked by the input triangulation, so, on every shared mesh,
    // is the punctured plane's exact solution (the two agree wherever both exist): as a fallback
    // it goes straight to flips.
    x = punctured_plane_images(mesh, positions, std::move(lengths), options,
                               fallback && options.allow_flips, map, lent);
    // A pole the caller chose can sit where the punctured flow cannot go (a link edge that the
    // sphere's Delaunay triangulation would flip: default_pole). The normalised image does not
    // depend on the pole, only the way to it does: the default pole is tried next (with flips
    // or without, as allowed: the stall is the pole's, and on the cube of planar grids the
    // default pole needs none).
    if (x.empty() && options.pole >= 0) {
      EdgeData<double> again = edge_lengths(mesh, positions);
      const int other = default_pole(mesh, again);
      if (other >= 0 && other != options.pole) {
        const std::string stalled = map.message;
        SphereMapOptions retry = options;
        retry.pole = other;
        map.used_flips = false;  // the counts add up; the flips are the new flow's
        x = punctured_plane_images(mesh, positions, std::move(again), retry,
                                   fallback && options.allow_flips, map, lent);
        map.requested_pole = options.pole;
        if (x.empty())
          map.message = fmt::format("{} (before that, with pole {}: {})", map.message,
                                    options.pole, stalled);
      }
    }
    if (x.empty() && !first.empty())
      map.message =
          fmt::format("{} (before that, the spherical flow on the input triangulation: {})",
                      map.message, first);
  }
  auto done = [&] {
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  };
  if (x.empty()) return done();

  const std::vector<double> w = vertex_weights(mesh, positions);
  MobiusCentering centering =
      center_mobius(x, w, options.centering_tolerance, options.max_centering_iterations);
  map.centering_iterations = centering.iterations;
  if (map.used_flips) {
    // The repair moves a few vertices a little: centre again (a transformation near the identity).
    map.untangled_vertices = untangle_on_sphere(mesh, x);
    if (map.untangled_vertices > 0) {
      centering =
          center_mobius(x, w, options.centering_tolerance, options.max_centering_iterations);
      map.centering_iterations += centering.iterations;
    }
  }
  if (!centering.converged) {
    map.status = FlowStatus::max_iterations;
    map.message = fmt::format(
        "map_to_sphere: the Mobius centering left |centroid| = {:.3g} after {} iterations "
        "(tolerance {:.3g})",
        centering.centroid.norm(), map.centering_iterations, options.centering_tolerance);
  }
  canonical_rotation(mesh, x);
  double total = 0;
  for (Vertex v : mesh.vertices()) {
    map.centroid += w[v.idx] * x[v.idx];
    total += w[v.idx];
  }
  map.centroid /= total;
  map.vertex_sphere = x;
  map.vertex_uv.assign(x.size(), Vec2::Zero());
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_vertices()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx)
                        if (!mesh.is_isolated(Vertex(idx)))
                          map.vertex_uv[static_cast<std::size_t>(idx)] =
                              stereographic(x[static_cast<std::size_t>(idx)]);
                    });
  map.corner_uv.resize(3 * static_cast<std::size_t>(mesh.num_faces()));
  std::vector<char> crowded(static_cast<std::size_t>(mesh.num_faces()), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces()),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const auto vs = mesh.face_vertices(Face(idx));
                        const std::size_t f = static_cast<std::size_t>(idx);
                        double longest = 0;
                        for (int k = 0; k < 3; ++k) {
                          map.corner_uv[3 * f + k] = map.vertex_uv[vs[k].idx];
                          longest = std::max(longest,
                                             (x[vs[k].idx] - x[vs[(k + 1) % 3].idx]).norm());
                        }
                        crowded[f] = !(longest >= 2e-10);
                      }
                    });
  for (Face f : mesh.faces())
    if (crowded[f.idx]) map.crowded_faces.push_back(f.idx);
  std::vector<char>().swap(crowded);
  map.distortion = chordal_distortion(mesh, positions, x);
  return done();
}

}  // namespace

SphereMap map_to_sphere(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                        const SphereMapOptions& options) {
  return sphere_map(mesh, positions, options, nullptr);
}

SphereMap map_to_sphere_lent(SurfaceMesh& mesh, std::span<const Vec3> positions,
                             const SphereMapOptions& options) {
  return sphere_map(mesh, positions, options, &mesh);
}

}  // namespace ricci
