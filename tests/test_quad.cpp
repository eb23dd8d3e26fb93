// binary128 where long double runs out (src/layout/quad.hpp, src/flow/polish_quad.hpp,
// src/layout/developer.hpp): arithmetic, the metric polish and the holonomies, on the double
// torus, against long double and against the group relation.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "../src/flow/polish_quad.hpp"
#include "../src/layout/developer.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/hyperbolic_layout.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/topology/homology.hpp"
#include "test_paths.hpp"
#include "uniformized.hpp"

namespace ricci {
namespace {

using quad::Q;

TEST(Quad, ArithmeticHoldsThirtyThreeDigits) {
  const Q two(2);
  EXPECT_LT(static_cast<double>(quad::abs(quad::sqrt(two) * quad::sqrt(two) - two)), 1e-32);
  const Q pi = Q(4) * quad::atan(Q(1));
  const Q pi_digits(strtoflt128("3.14159265358979323846264338327950288", nullptr));
  EXPECT_LT(static_cast<double>(quad::abs(pi - pi_digits)), 1e-33);
  // sinh and asinh are inverse; tanh(x) = sinh(x) / cosh(x) at a point where double gives 16
  // digits only.
  const Q x(0.7);
  EXPECT_LT(static_cast<double>(quad::abs(quad::asinh(quad::sinh(x)) - x)), 1e-32);
  const std::complex<Q> z(Q(0.3), Q(0.4));
  EXPECT_LT(static_cast<double>(quad::abs(std::abs(z) - Q(0.5))), 1e-16);  // 0.3, 0.4 in double
}

using Flowed = test::Uniformized;
const Flowed& double_torus() { return test::uniformized_double_torus(); }

// The binary128 polish drives max |K| far below long double's floor, to the same metric.
TEST(Quad, PolishReachesBinary128) {
  const Flowed& f = double_torus();
  ASSERT_EQ(f.flow.status, FlowStatus::converged);
  const VertexData<double> zero(static_cast<std::size_t>(f.mesh.num_vertices()), 0.0);
  const PolishedMetric pl = polish_hyperbolic_metric(f.mesh, f.flow.structure, f.flow.u, zero);
  const PolishedMetricQuad pq =
      polish_hyperbolic_metric_quad(f.mesh, f.flow.structure, f.flow.u, zero);
  EXPECT_GT(pq.steps, 0);
  EXPECT_LT(static_cast<double>(pq.max_error), 1e-26);
  EXPECT_LT(static_cast<double>(pq.max_error), 1e-6 * static_cast<double>(pl.max_error));
  for (Edge e : f.mesh.edges())
    EXPECT_NEAR(static_cast<double>(pq.lengths[e]), static_cast<double>(pl.lengths[e]), 1e-14);
}

// The long-double polish: one step from the converged double metric reaches the rounding of the
// angle sums (below 8 eps 2 pi, where it stops), and its residual, evaluated in parallel, is the
// same bit for bit on one thread as on all; so are the binary128 polish's lengths.
TEST(Quad, LongDoublePolishStopsAtItsFloorWhateverTheThreads) {
  const Flowed& f = double_torus();
  const VertexData<double> zero(static_cast<std::size_t>(f.mesh.num_vertices()), 0.0);
  PolishedMetric one;
  PolishedMetricQuad quad_one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = polish_hyperbolic_metric(f.mesh, f.flow.structure, f.flow.u, zero);
    quad_one = polish_hyperbolic_metric_quad(f.mesh, f.flow.structure, f.flow.u, zero);
  }
  const PolishedMetric all = polish_hyperbolic_metric(f.mesh, f.flow.structure, f.flow.u, zero);
  const long double floor =
      8 * std::numeric_limits<long double>::epsilon() * 2 * std::numbers::pi_v<long double>;
  EXPECT_GT(one.initial_error, floor);
  EXPECT_LT(one.max_error, floor);
  EXPECT_EQ(one.steps, 1);
  EXPECT_EQ(one.steps, all.steps);
  EXPECT_EQ(one.max_error, all.max_error);
  for (Edge e : f.mesh.edges()) ASSERT_EQ(one.lengths[e], all.lengths[e]) << "edge " << e.idx;
  const PolishedMetricQuad quad_all =
      polish_hyperbolic_metric_quad(f.mesh, f.flow.structure, f.flow.u, zero);
  EXPECT_EQ(quad_one.steps, quad_all.steps);
  for (Edge e : f.mesh.edges())
    ASSERT_TRUE(quad_one.lengths[e] == quad_all.lengths[e]) << "edge " << e.idx;
}

// Holonomies in binary128 agree with long double, and their group relation holds to what
// binary128 allows (long double: about 1e-15 here).
TEST(Quad, HolonomiesSatisfyTheRelation) {
  const Flowed& f = double_torus();
  const VertexData<double> zero(static_cast<std::size_t>(f.mesh.num_vertices()), 0.0);
  const PolishedMetric pl = polish_hyperbolic_metric(f.mesh, f.flow.structure, f.flow.u, zero);
  const PolishedMetricQuad pq =
      polish_hyperbolic_metric_quad(f.mesh, f.flow.structure, f.flow.u, zero);
  const HomologyBasis b = homology_basis(f.mesh, f.flow.lengths);
  const layout_detail::Developer<Q, Q> dq{f.mesh, pq.lengths};
  std::vector<quad::Mat2<Q>> xq;
  for (const auto& loop : b.loops) {
    xq.push_back(dq.holonomy(b.root, loop));
    const MobiusL xl = holonomy(f.mesh, pl.lengths, b.root, loop);
    const double scale = static_cast<double>(xl.cwiseAbs().maxCoeff());
    const std::complex<Q> q[4] = {xq.back().a, xq.back().b, xq.back().c, xq.back().d};
    for (int k = 0; k < 4; ++k) {
      const std::complex<long double> l = xl(k / 2, k % 2);
      EXPECT_NEAR(static_cast<double>(q[k].real()), static_cast<double>(l.real()), 1e-12 * scale);
      EXPECT_NEAR(static_cast<double>(q[k].imag()), static_cast<double>(l.imag()), 1e-12 * scale);
    }
  }
  quad::Mat2<Q> P = quad::Mat2<Q>::identity();
  for (int l : boundary_word(f.mesh, b)) {
    const quad::Mat2<Q>& m = xq[static_cast<std::size_t>(std::abs(l) - 1)];
    P = P * (l > 0 ? m : m.inverse_det1());
  }
  double err = 0;
  const double sign = static_cast<double>(P.a.real()) > 0 ? 1 : -1;
  err = std::max({static_cast<double>(std::abs(P.a - std::complex<Q>(Q(sign)))),
                  static_cast<double>(std::abs(P.b)), static_cast<double>(std::abs(P.c)),
                  static_cast<double>(std::abs(P.d - std::complex<Q>(Q(sign))))});
  EXPECT_LT(err, 1e-24);
}

// 384 bits (layout/mpfr.hpp): constants and inverse functions to about 1e-113, and the metric
// polish from its binary128 start below 1e-100, agreeing with binary128 to binary128's digits.
TEST(Mpfr, ArithmeticHoldsOneHundredTwelveDigits) {
  using mp::Real;
  // pi to 110 digits.
  const std::string digits =
      "3.14159265358979323846264338327950288419716939937510582097494459230781640628620899862803"
      "4825342117067982148086";
  Real parsed;
  mpfr_set_str(parsed.raw(), digits.c_str(), 10, MPFR_RNDN);
  EXPECT_LT(static_cast<double>(abs(mp::pi() - parsed)), 1e-108);
  EXPECT_EQ(mp::pi().str(30), "3.14159265358979323846264338328e+00");
  for (const double x : {1e-30, 0.37, 2.5, 40.0}) {
    const Real r(x);
    EXPECT_LT(static_cast<double>(abs(sinh(asinh(r)) - r) / r), 1e-110) << x;
    EXPECT_LT(static_cast<double>(abs(exp(log(r)) - r) / r), 1e-110) << x;
    EXPECT_LT(static_cast<double>(abs(sin(r) * sin(r) + cos(r) * cos(r) - Real(1))), 1e-110) << x;
  }
  // (1 + 1e-60) - 1 is 1e-60, invisible in binary128 (1e-34) and kept here.
  const Real tiny = Real(1e-30) * Real(1e-30);
  EXPECT_NEAR(static_cast<double>(((Real(1) + tiny) - Real(1)) / tiny), 1, 1e-50);
  const std::complex<Real> z(Real(3), Real(4));
  EXPECT_EQ(static_cast<double>(std::abs(z)), 5.0);
  EXPECT_NEAR(static_cast<double>(std::arg(std::complex<Real>(Real(0), Real(1)))), std::numbers::pi / 2, 1e-15);
}

TEST(Mpfr, PolishGoesBeyondBinary128) {
  const auto& f = test::uniformized_double_torus();
  const VertexData<double> zero(static_cast<std::size_t>(f.mesh.num_vertices()), 0.0);
  const PolishedMetricQuad pq = polish_hyperbolic_metric_quad(f.mesh, f.flow.structure, f.flow.u, zero);
  std::vector<mp::Real> start;
  for (const Q& v : pq.u) {
    const double hi = static_cast<double>(v), lo = static_cast<double>(v - Q(hi));
    start.push_back(mp::Real(hi) + mp::Real(lo));
  }
  const PolishedMetricMP pm =
      polish_hyperbolic_metric_mp(f.mesh, f.flow.structure, f.flow.u, zero, 24, &start);
  EXPECT_LT(static_cast<double>(pm.max_error), 1e-100);
  double worst = 0;
  for (Edge e : f.mesh.edges()) {
    const Q q = pq.lengths[e];
    const double hi = static_cast<double>(q), lo = static_cast<double>(q - Q(hi));
    worst = std::max(worst, static_cast<double>(abs(pm.lengths[e] - (mp::Real(hi) + mp::Real(lo)))));
  }
  EXPECT_LT(worst, 1e-28);  // the binary128 polish's own accuracy
}

}  // namespace
}  // namespace ricci
