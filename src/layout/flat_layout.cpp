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
  // The third corner of the face of h, given positions a (tail of h) and b (tip of h), on the
  // left of a -> b.
  auto apex = [&](Halfedge h, const Vec2& a, const Vec2& b) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::euclidean, l))
      throw InvalidInput(
          fmt::format("layout_flat: face {} violates the triangle inequality", mesh.face(h).idx));
    const Vec2 xy = euclidean_apex(l);  // in the frame of a -> b
    const Vec2 d = (b - a) / l[0];
    const Vec2 n(-d.y(), d.x());
    return Vec2(a + xy.x() * d + xy.y() * n);
  };
  FlatLayout out;
  layout_detail::develop(mesh, cut, start, apex, out);
  return out;
}

}  // namespace ricci
