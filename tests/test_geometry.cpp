// Triangle geometry in E2, H2, S2: angles against closed forms and the cosine laws, areas against
// angle sums (Gauss-Bonnet for one triangle), the derivative cosine law against finite
// differences, accuracy on needles and caps.
#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"
#include "ricci/quality/distortion.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;
constexpr Geometry kAll[] = {Geometry::euclidean, Geometry::hyperbolic, Geometry::spherical};

// cos t_k by the cosine law of each geometry, for comparison with the half-angle formula.
double cosine_law(Geometry g, const Lengths3& l, int k) {
  const double a = l[(k + 1) % 3], b = l[(k + 2) % 3], c = l[k];
  switch (g) {
    case Geometry::euclidean:
      return (a * a + b * b - c * c) / (2 * a * b);
    case Geometry::hyperbolic:
      return (std::cosh(a) * std::cosh(b) - std::cosh(c)) / (std::sinh(a) * std::sinh(b));
    case Geometry::spherical:
      return (std::cos(c) - std::cos(a) * std::cos(b)) / (std::sin(a) * std::sin(b));
  }
  return 0;
}

TEST(Triangle, EquilateralClosedForms) {
  // E2: pi/3. S2 with side pi/2: the octant, right angles, area pi/2. H2 side a: cos t =
  // cosh a / (1 + cosh a).
  const Angles3 e = triangle_angles(Geometry::euclidean, {1, 1, 1});
  for (double t : e) EXPECT_NEAR(t, pi / 3, 1e-15);
  EXPECT_NEAR(triangle_area(Geometry::euclidean, {2, 2, 2}), std::sqrt(3.0), 1e-15);
  const Angles3 s = triangle_angles(Geometry::spherical, {pi / 2, pi / 2, pi / 2});
  for (double t : s) EXPECT_NEAR(t, pi / 2, 1e-15);
  EXPECT_NEAR(triangle_area(Geometry::spherical, {pi / 2, pi / 2, pi / 2}), pi / 2, 1e-14);
  const double a = 1.3;
  const Angles3 h = triangle_angles(Geometry::hyperbolic, {a, a, a});
  for (double t : h) EXPECT_NEAR(std::cos(t), std::cosh(a) / (1 + std::cosh(a)), 1e-14);
}

TEST(Triangle, AnglesMatchCosineLawsAndAreasMatchAngleSums) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.05, 1.0);
  for (Geometry g : kAll) {
    for (int trial = 0; trial < 2000; ++trial) {
      Lengths3 l = {U(rng), U(rng), U(rng)};
      if (!is_valid_triangle(g, l)) continue;
      const Angles3 t = triangle_angles(g, l);
      double sum = 0;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(std::cos(t[k]), cosine_law(g, l, k), 1e-11) << to_string(g);
        sum += t[k];
      }
      // Angle excess / defect equals the area, computed independently (Heron / L'Huilier).
      const double area = triangle_area(g, l);
      const double excess = g == Geometry::euclidean    ? sum - pi
                            : g == Geometry::hyperbolic ? pi - sum - area
                                                        : sum - pi - area;
      EXPECT_NEAR(excess, 0, 1e-13) << to_string(g);
    }
  }
}

TEST(Triangle, NeedlesAndCapsKeepRelativeAccuracy) {
  // Needle: sides 1, 1, 1e-8: the small angle is 1e-8 to relative precision.
  const Angles3 n = triangle_angles(Geometry::euclidean, {1e-8, 1, 1});
  EXPECT_NEAR(n[0] / 1e-8, 1.0, 1e-12);
  // Cap: sides 1, 1, 2 - 1e-10: the angle opposite the long side is close to pi; the small ones
  // are 2 * sqrt(1e-10) ~ 2e-5 to high relative accuracy (Heron with cancellation would lose it).
  const double long_side = 2 - 1e-10;
  const double d = 2 - long_side;  // exact (Sterbenz): the d the rounded side really has
  const Angles3 c = triangle_angles(Geometry::euclidean, {long_side, 1, 1});
  const double exact = 2 * std::asin(std::sqrt(d) / 2);  // 1 - cos t = d / 2
  EXPECT_NEAR(c[1] / exact, 1.0, 1e-12);
  EXPECT_NEAR(c[2] / exact, 1.0, 1e-12);
  EXPECT_NEAR(c[0] + c[1] + c[2], pi, 1e-15);
}

// euclidean_cotangent: closed forms (equilateral 1/sqrt 3; the 3-4-5 triangle 4/3, 3/4 and 0 at
// the right angle), then needles and caps against long double, where the law of cosines in double
// loses digits: the half-angle form keeps the error within a few ulps of 1 / sin t (absolute).
TEST(Triangle, CotangentsFromTheHalfAngleLaw) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(euclidean_cotangent({1, 1, 1}, i), 1 / std::sqrt(3.0), 4e-16);
  EXPECT_NEAR(euclidean_cotangent({3, 4, 5}, 0), 4.0 / 3, 4e-16);
  EXPECT_NEAR(euclidean_cotangent({3, 4, 5}, 1), 3.0 / 4, 4e-16);
  EXPECT_NEAR(euclidean_cotangent({3, 4, 5}, 2), 0.0, 4e-16);
  auto reference = [](const Lengths3& l, int i) {
    return static_cast<double>(test::reference_cotangent(l, i));
  };

  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0;
  for (int k = 0; k < 2000; ++k) {
    // Needles (one side 10^-1 .. 10^-6 of the others) and caps (one side nearly the sum).
    const double small = std::pow(10.0, -1 - 5 * u(rng)), b = 1 + u(rng);
    const Lengths3 needle = {small, b, b + small * (u(rng) - 0.5)};
    const Lengths3 cap = {b + 1 - small * small, b, 1};
    for (const Lengths3& l : {needle, cap}) {
      if (!is_valid_triangle(Geometry::euclidean, l)) continue;
      ++tested;
      const Angles3 t = triangle_angles(Geometry::euclidean, l);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(euclidean_cotangent(l, i), reference(l, i), 8e-16 / std::sin(t[i]))
            << l[0] << " " << l[1] << " " << l[2] << " corner " << i;
    }
  }
  EXPECT_GT(tested, 3000);
}

// euclidean_apex: the 3-4-5 triangle exactly; on needles and caps the apex lies at distances
// l[2] and l[1] from (0, 0) and (l[0], 0) to a few ulps of the longest side (checked in long
// double), and agrees with the trigonometric construction a + l[2] (cos t, sin t).
TEST(Triangle, ApexFromTheLengthsAlone) {
  const Eigen::Vector2d p = euclidean_apex({5, 4, 3});  // 3 from (0,0), 4 from (5,0)
  EXPECT_NEAR(p.x(), 9.0 / 5, 1e-15);
  EXPECT_NEAR(p.y(), 12.0 / 5, 1e-15);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0;
  for (int k = 0; k < 2000; ++k) {
    const double small = std::pow(10.0, -1 - 5 * u(rng)), b = 1 + u(rng);
    const Lengths3 needle_base = {small, b, b + small * (u(rng) - 0.5)};  // a short base
    const Lengths3 needle_side = {b, small, b + small * (u(rng) - 0.5)};  // a short side
    const Lengths3 cap = {b + 1 - small * small, b, 1};                  // the base nearly the sum
    for (const Lengths3& l : {needle_base, needle_side, cap}) {
      if (!is_valid_triangle(Geometry::euclidean, l)) continue;
      ++tested;
      const Eigen::Vector2d q = euclidean_apex(l);
      EXPECT_GT(q.y(), 0);
      const long double x = q.x(), y = q.y(), longest = std::max({l[0], l[1], l[2]});
      const long double d0 = std::sqrt(x * x + y * y), d1 = std::sqrt((x - l[0]) * (x - l[0]) + y * y);
      EXPECT_LE(std::abs(d0 - l[2]), 8e-16L * longest) << l[0] << " " << l[1] << " " << l[2];
      EXPECT_LE(std::abs(d1 - l[1]), 8e-16L * longest) << l[0] << " " << l[1] << " " << l[2];
      const double t = triangle_angle(Geometry::euclidean, l, 1);
      EXPECT_LE((q - l[2] * Eigen::Vector2d(std::cos(t), std::sin(t))).norm(), 4e-15 * longest);
    }
  }
  EXPECT_GT(tested, 5000);
}

TEST(Triangle, InvalidTrianglesUseLuoExtension) {
  for (Geometry g : kAll) {
    EXPECT_FALSE(is_valid_triangle(g, {0.1, 0.1, 0.3}));
    const Angles3 t = triangle_angles(g, {0.1, 0.1, 0.3});
    EXPECT_EQ(t[2], pi);
    EXPECT_EQ(t[0], 0);
    EXPECT_EQ(triangle_area(g, {0.1, 0.1, 0.3}), 0);
    EXPECT_FALSE(is_valid_triangle(g, {0.0, 0.1, 0.1}));
  }
  EXPECT_FALSE(is_valid_triangle(Geometry::spherical, {2.2, 2.2, 2.2}));  // perimeter > 2 pi
  EXPECT_TRUE(is_valid_triangle(Geometry::hyperbolic, {2.2, 2.2, 2.2}));
}

// triangle_metric is the three functions fused on one half perimeter, and triangle_angle one of
// the angles alone: bitwise the same results,
// on valid triangles (random, isosceles, needles, caps) and on invalid ones (too long an edge,
// a zero, an infinite and a NaN length, an S2 perimeter above 2 pi).
TEST(Triangle, FusedMetricIsBitwiseTheSeparateFunctions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.01, 1.5);
  std::vector<Lengths3> cases = {{1, 1, 1},       {1, 1, 1.5},       {1.5, 1, 1},     {1, 1.5, 1},
                                 {1, 1e-9, 1},    {1, 1, 2 - 1e-12}, {0.1, 0.1, 0.3}, {0, 0.1, 0.1},
                                 {2.2, 2.2, 2.2}, {1, 1, INFINITY},  {1, NAN, 1},     {-1, 1, 1}};
  for (int k = 0; k < 2000; ++k) cases.push_back({unit(rng), unit(rng), unit(rng)});
  for (Geometry g : kAll)
    for (const Lengths3& l : cases) {
      const TriangleMetric m = triangle_metric(g, l);
      EXPECT_EQ(m.valid, is_valid_triangle(g, l));
      const Angles3 t = triangle_angles(g, l);
      const double area = triangle_area(g, l);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(m.angle[i]), std::bit_cast<std::uint64_t>(t[i]));
        // One corner's angle alone (the layouts' apex): the same bits.
        EXPECT_EQ(std::bit_cast<std::uint64_t>(triangle_angle(g, l, i)),
                  std::bit_cast<std::uint64_t>(t[i]));
      }
      EXPECT_EQ(std::bit_cast<std::uint64_t>(m.area), std::bit_cast<std::uint64_t>(area));
    }
  EXPECT_THROW(triangle_angle(Geometry::euclidean, {1, 1, 1}, 3), InvalidInput);
}

// Relabelling the corners relabels the angles exactly, ties included: the lengths are sorted
// before the differences s - l_i are formed, and tied lengths get the same difference.
// The isosceles cases exercise the ties.
TEST(Triangle, AnglesAreExactlyEquivariantUnderRelabelling) {
  const std::vector<Lengths3> cases = {{1, 1, 1},    {1, 1, 1.7},     {0.3, 1, 1},
                                       {1, 1e-8, 1}, {0.4, 0.5, 0.6}, {1, 1, 1e-12}};
  const std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (Geometry g : kAll)
    for (const Lengths3& l : cases) {
      const Angles3 t = triangle_angles(g, l);
      for (const auto& p : perms) {
        const Lengths3 lp = {l[p[0]], l[p[1]], l[p[2]]};
        const Angles3 tp = triangle_angles(g, lp);
        for (int i = 0; i < 3; ++i) EXPECT_EQ(tp[i], t[p[i]]) << to_string(g) << " corner " << i;
        // The area multiplies the differences in corner order: equal to rounding only.
        EXPECT_DOUBLE_EQ(triangle_area(g, lp), triangle_area(g, l));
      }
    }
}

TEST(Triangle, DerivativeCosineLawMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  for (Geometry g : kAll) {
    int tested = 0;
    while (tested < 200) {
      Lengths3 l = {U(rng), U(rng), U(rng)};
      if (!is_valid_triangle(g, l)) continue;
      ++tested;
      const Eigen::Matrix3d J = angle_length_jacobian(g, l, triangle_angles(g, l));
      const double h = 1e-6;
      for (int j = 0; j < 3; ++j) {
        Lengths3 lp = l, lm = l;
        lp[j] += h;
        lm[j] -= h;
        if (!is_valid_triangle(g, lp) || !is_valid_triangle(g, lm)) continue;
        const Angles3 tp = triangle_angles(g, lp), tm = triangle_angles(g, lm);
        for (int i = 0; i < 3; ++i) {
          const double fd = (tp[i] - tm[i]) / (2 * h);
          EXPECT_NEAR(J(i, j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << to_string(g);
        }
      }
      // Angle sum is constant in E2: the columns of J sum to zero.
      if (g == Geometry::euclidean) {
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(J.col(j).sum(), 0, 1e-9);
      }
    }
  }
}

// measure_distortion on per-face maps with closed forms, over several of its blocks of 4096
// faces: faces scaled by 1 or 2 in turn (conformal: K = 1, no angle error; log area ratios 0 and
// 2 ln 2 on equal areas: spread ln 2), then every third face stretched by 2 along x instead
// (K = 2). On one thread and on all the same bits; against the plain two-pass sums to rounding.
TEST(Distortion, ClosedFormsOnPerFaceMapsAndTheSameOnAnyThreadCount) {
  const TriangleMesh g = test::grid(80, 80, 1.0, 1.0);  // 12800 faces of one area
  const std::size_t nf = g.triangles.size();
  ASSERT_GT(nf, 3u * 4096);
  std::vector<Vec2> uv(3 * nf);
  auto fill = [&](bool stretch) {
    for (std::size_t f = 0; f < nf; ++f)
      for (std::size_t k = 0; k < 3; ++k) {
        const Vec3& p = g.positions[static_cast<std::size_t>(g.triangles[f][k])];
        const double s = f % 2 ? 2.0 : 1.0;
        uv[3 * f + k] = stretch && f % 3 == 0 ? Vec2(2 * p.x(), p.y()) : Vec2(s * p.x(), s * p.y());
      }
  };
  fill(false);
  const Distortion d = measure_distortion(g, uv);
  EXPECT_NEAR(d.qc_mean, 1, 1e-13);
  EXPECT_NEAR(d.qc_max, 1, 1e-13);
  EXPECT_LT(d.angle_max, 1e-13);
  EXPECT_NEAR(d.log_area_std, std::log(2.0), 1e-13);
  EXPECT_EQ(d.flipped_faces, 0);
  EXPECT_EQ(d.degenerate_faces, 0);
  fill(true);
  const Distortion s = measure_distortion(g, uv);
  Distortion one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = measure_distortion(g, uv);
  }
  EXPECT_EQ(s.qc_mean, one.qc_mean);
  EXPECT_EQ(s.angle_mean, one.angle_mean);
  EXPECT_EQ(s.log_area_std, one.log_area_std);
  EXPECT_EQ(s.face_qc, one.face_qc);
  EXPECT_NEAR(s.qc_max, 2, 1e-13);
  int stretched = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    EXPECT_NEAR(s.face_qc[f], f % 3 == 0 ? 2.0 : 1.0, 1e-12) << f;
    stretched += f % 3 == 0;
  }
  EXPECT_NEAR(s.qc_mean, (2.0 * stretched + (static_cast<double>(nf) - stretched)) / static_cast<double>(nf), 1e-13);
  // The plain sums: log ratios ln 2 (stretched), 0 or 2 ln 2, weighted alike.
  std::vector<double> x(nf);
  for (std::size_t f = 0; f < nf; ++f)
    x[f] = f % 3 == 0 ? std::log(2.0) : f % 2 ? 2 * std::log(2.0) : 0.0;
  double mean = 0, var = 0;
  for (double v : x) mean += v / static_cast<double>(nf);
  for (double v : x) var += (v - mean) * (v - mean) / static_cast<double>(nf);
  EXPECT_NEAR(s.log_area_std, std::sqrt(var), 1e-13);
  EXPECT_GT(s.angle_mean, 0.01);
  // One face flipped (its image mirrored) and one image collapsed to a point.
  uv[3] = Vec2(-uv[3].x(), uv[3].y()), uv[4] = Vec2(-uv[4].x(), uv[4].y()), uv[5] = Vec2(-uv[5].x(), uv[5].y());
  uv[6] = uv[7] = uv[8] = Vec2(0.5, 0.5);
  const Distortion bad = measure_distortion(g, uv);
  EXPECT_EQ(bad.flipped_faces, 1);
  EXPECT_EQ(bad.degenerate_faces, 1);
  EXPECT_TRUE(std::isinf(bad.face_qc[2]));
}

}  // namespace
}  // namespace ricci
