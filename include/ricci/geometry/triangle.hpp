// Triangles of constant curvature given by their edge lengths: corner angles, areas and the
// derivative cosine law, in the three background geometries of the discrete Ricci flow.
//
// Conventions: corner i sits opposite edge i, so l[i] is the length of the edge opposite corner i
// and angle[i] the angle at corner i. s(x) = x, sinh x, sin x in E2, H2, S2.
//
// Angles come from the half-angle (tangent) laws, never acos of a rounded cosine:
//   E2  tan(t_i / 2) = sqrt( (s - l_j)(s - l_k) / (s (s - l_i)) )
//   H2  tan(t_i / 2) = sqrt( sinh(s - l_j) sinh(s - l_k) / (sinh s sinh(s - l_i)) )
//   S2  tan(t_i / 2) = sqrt( sin(s - l_j) sin(s - l_k) / (sin s sin(s - l_i)) )
// with s the half perimeter; the differences s - l_i are formed after sorting the lengths, as in
// Kahan's accurate Heron formula, so needles and caps keep full relative accuracy.
// Areas come from formulas independent of the angles, so Gauss-Bonnet is a real check:
//   E2  Heron (Kahan's form)
//   H2  tan(A/4) = sqrt( tanh(s/2) tanh((s-l_0)/2) tanh((s-l_1)/2) tanh((s-l_2)/2) )
//   S2  tan(A/4) = sqrt( tan(s/2) tan((s-l_0)/2) tan((s-l_1)/2) tan((s-l_2)/2) )  (L'Huilier)
// Derivative cosine law (Glickenstein; Zhang-Guo-Zeng-Luo-Yau-Gu, "The unified discrete surface
// Ricci flow", 2014): with A = s(l_j) s(l_k) sin t_i (the same for every i by the sine law),
//   d t_i / d l_i = s(l_i) / A,   d t_i / d l_j = -(s(l_i) / A) cos t_k.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string_view>

namespace ricci {

enum class Geometry { euclidean, hyperbolic, spherical };
const char* to_string(Geometry g);
Geometry geometry_from_string(std::string_view name);  // throws InvalidInput

// Gauss-Bonnet's area coefficient e: sum K_i + e * Area = 2 pi chi; e = 0, -1, +1 for E2, H2, S2.
constexpr double curvature_sign(Geometry g) {
  return g == Geometry::euclidean ? 0.0 : g == Geometry::hyperbolic ? -1.0 : 1.0;
}

using Lengths3 = std::array<double, 3>;
using Angles3 = std::array<double, 3>;

// True when the lengths are positive and finite, satisfy the strict triangle inequalities, and
// (S2) the perimeter is below 2 pi.
bool is_valid_triangle(Geometry g, const Lengths3& l);

// Corner angles. For an invalid triangle returns Luo's continuous extension: angle pi at the
// corner opposite a too-long edge (or, in S2, at every corner when the perimeter reaches 2 pi
// the result is pi, pi, pi), zero elsewhere; callers that need a valid metric check validity first.
Angles3 triangle_angles(Geometry g, const Lengths3& l);

// The angle at corner i alone (opposite l[i]): bitwise triangle_angles(g, l)[i], without the
// other two (the spherical and hyperbolic layouts need one angle per face: one atan2 and two
// square roots instead of three of each; the flat one takes euclidean_apex).
double triangle_angle(Geometry g, const Lengths3& l, int i);

// The cotangent of the angle at corner i (opposite l[i]) of a valid Euclidean triangle, from the
// half-angle law on the needle-stable differences d_k = s - l[k] (s the half perimeter):
//     cot t_i = (1 - tan^2(t_i / 2)) / (2 tan(t_i / 2)) = (s d_i - d_j d_k) / (2 sqrt(s d_i d_j d_k)),
// accurate to a few ulps of 1 / sin t_i also for needles and caps (the law of cosines loses
// l^2 / A digits at a needle's wide corners). No trigonometric function: the cotangent Laplacian
// of the Euclidean vertex-scaling Hessian (flow/hessian_assembly.hpp) uses it.
double euclidean_cotangent(const Lengths3& l, int i);

// The corner opposite l[0] of a valid Euclidean triangle, in the frame of that edge: with the
// other corners at (0, 0) and (l[0], 0), it lies at (x, y), y > 0, at distance l[2] from the
// first and l[1] from the second:
//     x = ((l[2] - l[1]) (l[2] + l[1]) + l[0]^2) / (2 l[0]),   y = 2 A / l[0],
// the difference of squares factored and A by the needle-stable Heron formula, so both are
// accurate to a few ulps of the longest side also for needles and caps. No trigonometric call
// (the flat layout develops one face per call).
Eigen::Vector2d euclidean_apex(const Lengths3& l);

// Area of a valid triangle (0 for an invalid one).
double triangle_area(Geometry g, const Lengths3& l);

// All three at once, from one sorted half perimeter: exactly (bitwise) is_valid_triangle,
// triangle_angles and triangle_area. The metric evaluation of a flow calls this per face.
struct TriangleMetric {
  bool valid = false;
  Angles3 angle{};
  double area = 0;
};
TriangleMetric triangle_metric(Geometry g, const Lengths3& l);

// J(i, j) = d angle[i] / d l[j] for a valid triangle with the given angles.
Eigen::Matrix3d angle_length_jacobian(Geometry g, const Lengths3& l, const Angles3& angles);

}  // namespace ricci
