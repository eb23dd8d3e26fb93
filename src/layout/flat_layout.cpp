#include "ricci/layout/flat_layout.hpp"

#include <fmt/format.h>

#include <cmath>

#include "develop.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"

namespace ricci {

FlatLayout layout_flat(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                       const EdgeData<char>& cut) {
  if (static_cast<int>(lengths.size()) != mesh.num_edges())
    throw InvalidInput(
        fmt::format("layout_flat: {} lengths for {} edges", lengths.size(), mesh.num_edges()));
  auto length = [&](Halfedge h) { return lengths[SurfaceMesh::edge(h)]; };
  auto start = [&](Halfedge h) { return std::pair<Vec2, Vec2>(Vec2(0, 0), Vec2(length(h), 0)); };
  // The third corner of the face of h in h's frame, a = 0 and b = 1 (as a complex number: the
  // apex divided by the length of h), and then given positions a (tail of h) and b (tip of h):
  // a + (b - a) w, on the left of a -> b.
  auto local = [&](Halfedge h) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::euclidean, l))
      throw InvalidInput(
          fmt::format("layout_flat: face {} violates the triangle inequality", mesh.face(h).idx));
    return Vec2(euclidean_apex(l) / l[0]);
  };
  auto place = [](Halfedge, const Vec2& a, const Vec2& b, const Vec2& w) {
    const Vec2 d = b - a;
    return Vec2(a.x() + d.x() * w.x() - d.y() * w.y(), a.y() + d.x() * w.y() + d.y() * w.x());
  };
  FlatLayout out;
  layout_detail::develop<layout_detail::Schedule::fused>(mesh, cut, start, local, place, out);
  return out;
}

}  // namespace ricci
