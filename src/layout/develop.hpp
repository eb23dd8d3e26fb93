// Internal: the traversal the layouts share. A metric is developed triangle by triangle across the
// edges of a breadth-first spanning tree of the dual graph, so the chain of developed triangles
// from the root to any face - along which rounding accumulates - is as short as the dual graph
// allows. The layouts differ only in where their points live (the plane, the sphere, the disk),
// how the first triangle is placed and how a triangle's third vertex follows from a developed
// edge.
//
// Where a face's third corner costs trigonometry (the Poincare disk, the sphere:
// Schedule::parallel_local), in three passes: the traversal itself (which halfedge each face is
// entered by, in breadth-first order); then, in parallel (TBB), each face's third corner in the
// frame of its entering halfedge; then, in traversal order, that corner carried to where the
// entering edge was developed (a few products and quotients per face). The local corner waits in
// the corner's own slot of out.corner until its face is placed: no memory beyond the traversal's.
// Where it is a square root and a few products (the plane: Schedule::fused), one pass does all:
// the memory traffic of the three passes costs more than the arithmetic they share out (a
// 4M-face disk: 0.79 s fused, 1.03 s in three passes).
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci::layout_detail {

enum class Schedule { fused, parallel_local };

// Fills out.corner (position of corner 3f + k), out.vertex (of each vertex's corner reached
// first; zero without faces), out.max_mismatch (largest |p - q| of two corners of one vertex
// joined across a crossed edge) and out.components of a layout struct.
//   start(h) -> std::pair<Point, Point>: where tail(h) and tip(h) go, h the first halfedge of a
//     component's first face (components are developed in face order);
//   local(h) -> Point: the third corner of h's face in h's own frame (tail(h) where start puts
//     it); called once per face, in parallel; it may throw (InvalidInput for a face that is no
//     triangle): the exception of the face first in traversal order is rethrown;
//   place(h, a, b, w) -> Point: that corner, w = local(h), with tail(h) at a and tip(h) at b.
// Edges marked in `cut` (empty: none) are not crossed. When `first` is valid, its face is the
// root of the first component and start() receives it. O(F) calls. Both schedules give the same
// bits (local, then place, for each face) and report the same first bad face.
template <Schedule schedule, class Layout, class Start, class Local, class Place>
void develop(const SurfaceMesh& mesh, const EdgeData<char>& cut, Start&& start, Local&& local,
             Place&& place, Layout& out, Halfedge first = Halfedge()) {
  using Point = std::decay_t<decltype(out.vertex.raw()[0])>;
  const int nf = mesh.num_faces();
  const bool has_cut = cut.size() != 0;
  out.corner =
      CornerData<Point>(static_cast<std::size_t>(mesh.num_corners()), Point(Point::Zero()));
  out.vertex =
      VertexData<Point>(static_cast<std::size_t>(mesh.num_vertices()), Point(Point::Zero()));
  out.max_mismatch = 0;
  out.components = 0;
  auto crossable = [&](Halfedge h) {
    return !mesh.is_boundary(SurfaceMesh::twin(h)) && !(has_cut && cut[SurfaceMesh::edge(h)]);
  };
  // Each corner's position, and each vertex's at its corner placed first.
  std::vector<char> placed_vertex(static_cast<std::size_t>(mesh.num_vertices()), 0);
  auto record = [&](Halfedge h, const Point& p) {
    out.corner[mesh.corner(h)] = p;
    const Vertex v = mesh.tail(h);
    if (!placed_vertex[static_cast<std::size_t>(v.idx)]) {
      placed_vertex[static_cast<std::size_t>(v.idx)] = 1;
      out.vertex[v] = p;
    }
  };
  if constexpr (schedule == Schedule::fused) {
    std::vector<char> placed_face(static_cast<std::size_t>(nf), 0);
    auto develop_face = [&](Halfedge t, const Point& a, const Point& b) {
      record(t, a);
      record(mesh.next(t), b);
      record(mesh.next(mesh.next(t)), place(t, a, b, local(t)));
      placed_face[static_cast<std::size_t>(mesh.face(t).idx)] = 1;
    };
    std::vector<int> queue;
    for (int r = first.valid() ? -1 : 0; r < nf; ++r) {
      const int root = r < 0 ? mesh.face(first).idx : r;
      if (placed_face[static_cast<std::size_t>(root)]) continue;
      ++out.components;
      const Halfedge h0 = r < 0 ? first : mesh.halfedge(Face(root));
      const auto [a, b] = start(h0);
      develop_face(h0, a, b);
      queue.assign(1, root);
      for (std::size_t q = 0; q < queue.size(); ++q) {
        Halfedge h = mesh.halfedge(Face(queue[q]));
        for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
          if (!crossable(h)) continue;
          const Halfedge t = SurfaceMesh::twin(h);
          const Face g = mesh.face(t);
          // h runs a -> b in this face; its twin runs b -> a in g, on the other side.
          const Point pa = out.corner[mesh.corner(h)];
          const Point pb = out.corner[mesh.corner(mesh.next(h))];
          if (placed_face[static_cast<std::size_t>(g.idx)]) {
            out.max_mismatch = std::max({out.max_mismatch, (out.corner[mesh.corner(t)] - pb).norm(),
                                         (out.corner[mesh.corner(mesh.next(t))] - pa).norm()});
            continue;
          }
          develop_face(t, pb, pa);
          queue.push_back(g.idx);
        }
      }
    }
    return;
  }
  // 1. The traversal: the entering halfedge of every face, in breadth-first order per component,
  // and where each component begins.
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(nf));
  std::vector<std::size_t> component_start;
  {
    std::vector<char> reached(static_cast<std::size_t>(nf), 0);
    for (int r = first.valid() ? -1 : 0; r < nf; ++r) {
      const int root = r < 0 ? mesh.face(first).idx : r;
      if (reached[static_cast<std::size_t>(root)]) continue;
      component_start.push_back(order.size());
      reached[static_cast<std::size_t>(root)] = 1;
      order.push_back(r < 0 ? first.idx : mesh.halfedge(Face(root)).idx);
      for (std::size_t q = component_start.back(); q < order.size(); ++q) {
        Halfedge h = mesh.halfedge(mesh.face(Halfedge(order[q])));
        for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
          if (!crossable(h)) continue;
          const Halfedge t = SurfaceMesh::twin(h);
          const auto g = static_cast<std::size_t>(mesh.face(t).idx);
          if (reached[g]) continue;
          reached[g] = 1;
          order.push_back(t.idx);
        }
      }
    }
  }
  out.components = static_cast<int>(component_start.size());
  auto apex_corner = [&](Halfedge h) { return mesh.corner(mesh.next(mesh.next(h))); };
  // 2. Each face's third corner in its entering halfedge's frame, in parallel.
  {
    std::mutex mutex;
    std::size_t failed_at = order.size();
    std::exception_ptr failure;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 2048),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t i = range.begin(); i != range.end(); ++i) {
                          const Halfedge h(order[i]);
                          try {
                            out.corner[apex_corner(h)] = local(h);
                          } catch (...) {
                            const std::lock_guard<std::mutex> lock(mutex);
                            if (i < failed_at) {
                              failed_at = i;
                              failure = std::current_exception();
                            }
                          }
                        }
                      });
    if (failure) std::rethrow_exception(failure);
  }
  // 3. In traversal order, each face from its developed entering edge.
  std::size_t next_component = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Halfedge t(order[i]);
    Point a, b;
    if (next_component < component_start.size() && component_start[next_component] == i) {
      ++next_component;
      std::tie(a, b) = start(t);
    } else {  // t runs a -> b in its face; its twin b -> a in the face it was entered from
      const Halfedge h = SurfaceMesh::twin(t);
      a = out.corner[mesh.corner(mesh.next(h))];
      b = out.corner[mesh.corner(h)];
    }
    const Point w = out.corner[apex_corner(t)];
    record(t, a);
    record(mesh.next(t), b);
    record(mesh.next(mesh.next(t)), place(t, a, b, w));
  }
  // The corners of one vertex on the two sides of every crossed edge.
  out.max_mismatch = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, mesh.num_edges(), 8192), 0.0,
      [&](const tbb::blocked_range<int>& range, double worst) {
        for (int i = range.begin(); i != range.end(); ++i) {
          const Halfedge h = SurfaceMesh::halfedge(Edge(i)), t = SurfaceMesh::twin(h);
          if (mesh.is_boundary(h) || !crossable(h)) continue;
          worst = std::max(
              {worst, (out.corner[mesh.corner(t)] - out.corner[mesh.corner(mesh.next(h))]).norm(),
               (out.corner[mesh.corner(mesh.next(t))] - out.corner[mesh.corner(h)]).norm()});
        }
        return worst;
      },
      [](double x, double y) { return std::max(x, y); });
}

}  // namespace ricci::layout_detail
