#include "ricci/layout/sphere_layout.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "develop.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"

namespace ricci {

SphereLayout layout_spherical(const SurfaceMesh& mesh, const EdgeData<double>& lengths) {
  if (static_cast<int>(lengths.size()) != mesh.num_edges())
    throw InvalidInput(
        fmt::format("layout_spherical: {} lengths for {} edges", lengths.size(), mesh.num_edges()));
  auto length = [&](Halfedge h) { return lengths[SurfaceMesh::edge(h)]; };
  // The first edge from the north pole along the meridian of +x.
  auto start = [&](Halfedge h) {
    return std::pair<Vec3, Vec3>(Vec3(0, 0, 1), Vec3(std::sin(length(h)), 0, std::cos(length(h))));
  };
  // The third corner of the face of h, given positions a (tail of h) and b (tip of h), on the
  // left of a -> b seen from outside: cos(arc) a + sin(arc) (cos(t) tangent + sin(t) left), the
  // arc from a to the apex and t the angle at a. local() has the three coefficients.
  auto local = [&](Halfedge h) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::spherical, l))
      throw InvalidInput(fmt::format(
          "layout_spherical: face {} is not a valid spherical triangle (triangle inequality or "
          "perimeter >= 2 pi)",
          mesh.face(h).idx));
    const double t1 = triangle_angle(Geometry::spherical, l, 1);  // at a
    const double arc = length(hp);                                // from a to the apex
    return Vec3(std::cos(arc), std::sin(arc) * std::cos(t1), std::sin(arc) * std::sin(t1));
  };
  auto place = [](Halfedge, const Vec3& a, const Vec3& b, const Vec3& w) {
    const Vec3 tangent = a.cross(b).normalized().cross(a);  // at a, towards b
    const Vec3 left = a.cross(tangent);
    return Vec3((w.x() * a + w.y() * tangent + w.z() * left).normalized());
  };
  SphereLayout out;
  layout_detail::develop<layout_detail::Schedule::parallel_local>(mesh, EdgeData<char>(), start,
                                                                local, place, out);
  return out;
}

}  // namespace ricci
