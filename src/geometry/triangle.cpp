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
  // The lengths in decreasing order (a >= b >= c) by three compare-exchanges, which keep tied
  // lengths in index order, as std::sort's insertion sort of three did: the same differences.
  int i0 = 0, i1 = 1, i2 = 2;
  if (l[i0] < l[i1]) std::swap(i0, i1);
  if (l[i1] < l[i2]) std::swap(i1, i2);
  if (l[i0] < l[i1]) std::swap(i0, i1);
  const double a = l[i0], b = l[i1], c = l[i2];
  HalfPerimeter h;
  h.s = (a + (b + c)) / 2;
  h.d[i0] = (c - (a - b)) / 2;
  h.d[i1] = (c + (a - b)) / 2;
  h.d[i2] = (a + (b - c)) / 2;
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

bool valid_lengths(const Lengths3& l) {
  for (double x : l)
    if (!(x > 0) || !std::isfinite(x)) return false;
  return true;
}

bool valid_half_perimeter(Geometry g, const HalfPerimeter& h) {
  if (!(h.d[0] > 0 && h.d[1] > 0 && h.d[2] > 0)) return false;
  return g != Geometry::spherical || h.s < pi;
}

// Luo's extension at an invalid triangle (see triangle_angles).
Angles3 degenerate_angles(Geometry g, const Lengths3& l, const HalfPerimeter& h) {
  if (g == Geometry::spherical && h.s >= pi && h.d[0] > 0 && h.d[1] > 0 && h.d[2] > 0)
    return {pi, pi, pi};
  const int longest = static_cast<int>(std::max_element(l.begin(), l.end()) - l.begin());
  Angles3 out = {0, 0, 0};
  out[longest] = pi;
  return out;
}

// The half-angle law at corner i: tan^2(t_i / 2) = S(s - l_j) S(s - l_k) / (S(s) S(s - l_i)).
double valid_angle(Geometry g, const HalfPerimeter& h, int i) {
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  const double num = s_of(g, h.d[j]) * s_of(g, h.d[k]);
  const double den = s_of(g, h.s) * s_of(g, h.d[i]);
  return 2 * std::atan2(std::sqrt(num), std::sqrt(den));
}

// All three, each S once (4 sinh in H2, not 12): bitwise valid_angle's products and quotients.
Angles3 valid_angles(Geometry g, const HalfPerimeter& h) {
  const double ss = s_of(g, h.s);
  const double sd[3] = {s_of(g, h.d[0]), s_of(g, h.d[1]), s_of(g, h.d[2])};
  Angles3 t;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    t[i] = 2 * std::atan2(std::sqrt(sd[j] * sd[k]), std::sqrt(ss * sd[i]));
  }
  return t;
}

double valid_area(Geometry g, const HalfPerimeter& h) {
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
  return valid_lengths(l) && valid_half_perimeter(g, half_perimeter(l));
}

Angles3 triangle_angles(Geometry g, const Lengths3& l) {
  const HalfPerimeter h = half_perimeter(l);
  if (!valid_lengths(l) || !valid_half_perimeter(g, h)) return degenerate_angles(g, l, h);
  return valid_angles(g, h);
}

double triangle_angle(Geometry g, const Lengths3& l, int i) {
  if (i < 0 || i > 2) throw InvalidInput(fmt::format("triangle_angle: corner {} of 0, 1, 2", i));
  const HalfPerimeter h = half_perimeter(l);
  if (!valid_lengths(l) || !valid_half_perimeter(g, h))
    return degenerate_angles(g, l, h)[static_cast<std::size_t>(i)];
  return valid_angle(g, h, i);
}

double euclidean_cotangent(const Lengths3& l, int i) {
  const HalfPerimeter h = half_perimeter(l);
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  return (h.s * h.d[i] - h.d[j] * h.d[k]) /
         (2 * std::sqrt(h.s * h.d[i]) * std::sqrt(h.d[j] * h.d[k]));
}

Eigen::Vector2d euclidean_apex(const Lengths3& l) {
  const HalfPerimeter h = half_perimeter(l);
  const double x = ((l[2] - l[1]) * (l[2] + l[1]) + l[0] * l[0]) / (2 * l[0]);
  // The area as sqrt(s d0) sqrt(d1 d2): two-factor products, in range to lengths of 1e+-154.
  const double y = 2 * (std::sqrt(h.s * h.d[0]) * std::sqrt(h.d[1] * h.d[2])) / l[0];
  return Eigen::Vector2d(x, y);
}

double triangle_area(Geometry g, const Lengths3& l) {
  if (!valid_lengths(l)) return 0;
  const HalfPerimeter h = half_perimeter(l);
  return valid_half_perimeter(g, h) ? valid_area(g, h) : 0;
}

TriangleMetric triangle_metric(Geometry g, const Lengths3& l) {
  const HalfPerimeter h = half_perimeter(l);
  TriangleMetric m;
  m.valid = valid_lengths(l) && valid_half_perimeter(g, h);
  if (!m.valid) {
    m.angle = degenerate_angles(g, l, h);
    return m;
  }
  m.angle = valid_angles(g, h);
  m.area = valid_area(g, h);
  return m;
}

Eigen::Matrix3d angle_length_jacobian(Geometry g, const Lengths3& l, const Angles3& t) {
  // Each sine, cosine and s(l_i) once (the Hessian assembly calls this per face).
  double sine[3], cosine[3], sl[3];
  for (int i = 0; i < 3; ++i) {
    sine[i] = std::sin(t[i]);
    cosine[i] = std::cos(t[i]);
    sl[i] = s_of(g, l[i]);
  }
  // A = s(l_1) s(l_2) sin t_0; the sine law makes the three expressions equal, and the one at the
  // angle closest to pi/2 is the best conditioned.
  int i0 = 0;
  for (int i = 1; i < 3; ++i)
    if (sine[i] > sine[i0]) i0 = i;
  const double A = sl[(i0 + 1) % 3] * sl[(i0 + 2) % 3] * sine[i0];
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) {
    const double c = sl[i] / A;
    for (int j = 0; j < 3; ++j) {
      if (j == i) {
        J(i, j) = c;
      } else {
        const int k = 3 - i - j;  // the third corner
        J(i, j) = -c * cosine[k];
      }
    }
  }
  return J;
}

}  // namespace ricci
