#include "ricci/geometry/triangle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ricci/error.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

// Half perimeter s and the differences s - l[i], accurate also for needles: with a >= b >= c,
// 2(s-a) = c - (a-b), 2(s-b) = c + (a-b), 2(s-c) = a + (b-c), 2s = a + (b+c).
struct HalfPerimeter {
  double s;
  std::array<double, 3> d;  // s - l[i]
};

HalfPerimeter half_perimeter(const Lengths3& l) {
  std::array<int, 3> idx = {0, 1, 2};
  std::sort(idx.begin(), idx.end(), [&](int x, int y) { return l[x] > l[y]; });
  const double a = l[idx[0]], b = l[idx[1]], c = l[idx[2]];
  HalfPerimeter h;
  h.s = (a + (b + c)) / 2;
  h.d[idx[0]] = (c - (a - b)) / 2;
  h.d[idx[1]] = (c + (a - b)) / 2;
  h.d[idx[2]] = (a + (b - c)) / 2;
  return h;
}

double s_of(Geometry g, double x) {
  switch (g) {
    case Geometry::euclidean:
      return x;
    case Geometry::hyperbolic:
      return std::sinh(x);
    case Geometry::spherical:
      return std::sin(x);
  }
  return x;
}

}  // namespace

const char* to_string(Geometry g) {
  switch (g) {
    case Geometry::euclidean:
      return "euclidean";
    case Geometry::hyperbolic:
      return "hyperbolic";
    case Geometry::spherical:
      return "spherical";
  }
  return "?";
}

Geometry geometry_from_string(std::string_view name) {
  if (name == "euclidean" || name == "E2") return Geometry::euclidean;
  if (name == "hyperbolic" || name == "H2") return Geometry::hyperbolic;
  if (name == "spherical" || name == "S2") return Geometry::spherical;
  throw InvalidInput(
      fmt::format("unknown geometry '{}': expected euclidean, hyperbolic or spherical", name));
}

bool is_valid_triangle(Geometry g, const Lengths3& l) {
  for (double x : l)
    if (!(x > 0) || !std::isfinite(x)) return false;
  const HalfPerimeter h = half_perimeter(l);
  if (!(h.d[0] > 0 && h.d[1] > 0 && h.d[2] > 0)) return false;
  return g != Geometry::spherical || h.s < pi;
}

Angles3 triangle_angles(Geometry g, const Lengths3& l) {
  if (!is_valid_triangle(g, l)) {
    const HalfPerimeter h = half_perimeter(l);
    if (g == Geometry::spherical && h.s >= pi && h.d[0] > 0 && h.d[1] > 0 && h.d[2] > 0)
      return {pi, pi, pi};
    const int longest = static_cast<int>(std::max_element(l.begin(), l.end()) - l.begin());
    Angles3 out = {0, 0, 0};
    out[longest] = pi;
    return out;
  }
  const HalfPerimeter h = half_perimeter(l);
  Angles3 t;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double num = s_of(g, h.d[j]) * s_of(g, h.d[k]);
    const double den = s_of(g, h.s) * s_of(g, h.d[i]);
    t[i] = 2 * std::atan2(std::sqrt(num), std::sqrt(den));
  }
  return t;
}

double triangle_area(Geometry g, const Lengths3& l) {
  if (!is_valid_triangle(g, l)) return 0;
  const HalfPerimeter h = half_perimeter(l);
  switch (g) {
    case Geometry::euclidean:
      return std::sqrt(h.s * h.d[0] * h.d[1] * h.d[2]);
    case Geometry::hyperbolic:
      return 4 * std::atan(std::sqrt(std::tanh(h.s / 2) * std::tanh(h.d[0] / 2) *
                                     std::tanh(h.d[1] / 2) * std::tanh(h.d[2] / 2)));
    case Geometry::spherical:
      return 4 * std::atan(std::sqrt(std::tan(h.s / 2) * std::tan(h.d[0] / 2) *
                                     std::tan(h.d[1] / 2) * std::tan(h.d[2] / 2)));
  }
  return 0;
}

Eigen::Matrix3d angle_length_jacobian(Geometry g, const Lengths3& l, const Angles3& t) {
  // A = s(l_1) s(l_2) sin t_0; the sine law makes the three expressions equal, and the one at the
  // angle closest to pi/2 is the best conditioned.
  int i0 = 0;
  for (int i = 1; i < 3; ++i)
    if (std::sin(t[i]) > std::sin(t[i0])) i0 = i;
  const double A = s_of(g, l[(i0 + 1) % 3]) * s_of(g, l[(i0 + 2) % 3]) * std::sin(t[i0]);
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) {
    const double c = s_of(g, l[i]) / A;
    for (int j = 0; j < 3; ++j) {
      if (j == i) {
        J(i, j) = c;
      } else {
        const int k = 3 - i - j;  // the third corner
        J(i, j) = -c * std::cos(t[k]);
      }
    }
  }
  return J;
}

}  // namespace ricci
