// Plane predicates shared by the layouts, the maps and the pictures.
#pragma once

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

// Twice the signed area of the plane triangle (a, b, c): positive when counter-clockwise.
inline double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

}  // namespace ricci
