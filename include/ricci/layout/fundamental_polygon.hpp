// The canonical fundamental polygon of a Fuchsian group given by canonical generators a_1, b_1,
// ..., a_g, b_g (prod [a_i, b_i] = +-1), and point location in the tiling of the Poincare disk by
// its images (Beardon, "The geometry of discrete groups", section 9.2: side pairings and
// Poincare's polygon theorem).
//
// Corners: with the relation letters m_0 m_1 ... m_{4g-1} = a_1 b_1 a_1^-1 b_1^-1 ... and the
// prefixes p_0 = 1, p_{k+1} = p_k m_k, corner c_k = p_k(0) (the base point 0 and its images);
// side k is the geodesic from c_k to c_{k+1}. Side k (letter m) and side j (letter m^-1) are
// paired by
//     T_k = p_k m_k p_j^-1,   T_k(c_j) = c_{k+1},  T_k(c_{j+1}) = c_k,   T_j = T_k^-1,
// which carries side j onto side k reversed, hence the polygon P onto the tile across side k.
// When P is simple with angle sum 2 pi (one vertex cycle), its images under the group tile the
// disk and every point has a unique image in P (up to its boundary).
//
// Point location walks the geodesic from a point o inside P to z through the tiles it crosses:
// in the Klein model, k = 2z / (1 + |z|^2), geodesics and the sides are straight segments; where
// the segment leaves P through side k, T_k^-1 = T_j brings the next tile back onto P, carrying the
// exit point onto side j and z along. The isometries accumulated map z into P. In long double.
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "ricci/layout/hyperbolic_layout.hpp"

namespace ricci {

struct FundamentalPolygon {
  std::vector<std::complex<long double>> corners;  // Poincare disk, c_0 = 0
  std::vector<int> partner;                        // side k is paired with side partner[k]
  std::vector<MobiusL> pairing;                    // T_k: side partner[k] onto side k
  bool simple = false;           // no two sides cross (checked in the Klein model)
  std::complex<long double> inside;  // a point inside P (Poincare), valid when simple
};

// Precondition: 2g >= 2 matrices a_1, b_1, ..., a_g, b_g of determinant 1.
FundamentalPolygon canonical_polygon(const std::vector<MobiusL>& canonical_generators);

// The sum of P's interior angles, each between the geodesic directions to the neighbouring
// corners (counter-clockwise from the next side to the previous): 2 pi for a fundamental polygon
// of one vertex cycle, whose area is then (4g - 2) pi - 2 pi = 4 pi (g - 1).
long double polygon_angle_sum(const FundamentalPolygon& polygon);

// The isometry g of the group with g(z) in P, or nullopt when P is not simple or the walk takes
// more than max_steps tiles.
std::optional<MobiusL> locate(const FundamentalPolygon& polygon, std::complex<long double> z,
                              int max_steps = 100000);
// The same with P's Klein-model corners given (klein_corners(polygon), below), for many points.
std::optional<MobiusL> locate(const FundamentalPolygon& polygon,
                              const std::vector<std::complex<long double>>& klein,
                              std::complex<long double> z, int max_steps = 100000);

// P moved by the isometry M that takes a centre of its corners to 0 (the fixed point of moving
// the corners' Klein-model mean to 0): corners M(c_k), pairings M T_k M^-1, a new inside point.
// *move receives M.
FundamentalPolygon centred(const FundamentalPolygon& polygon, MobiusL* move = nullptr);

// Whether the Poincare-disk point z lies inside P (crossing number in the Klein model).
bool contains(const FundamentalPolygon& polygon, std::complex<long double> z);

// The same for many points: P's corners in the Klein model (2 z / (1 + |z|^2), where its sides
// are straight), once, and whether the Klein-model point x lies inside them.
std::vector<std::complex<long double>> klein_corners(const FundamentalPolygon& polygon);
bool contains_klein(const std::vector<std::complex<long double>>& klein,
                    std::complex<long double> x);

}  // namespace ricci
