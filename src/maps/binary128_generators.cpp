#include "binary128_generators.hpp"

#include <algorithm>
#include <cstdlib>

#include "../flow/polish_quad.hpp"
#include "../layout/developer.hpp"
#include "ricci/error.hpp"

namespace ricci::maps_detail {

namespace {

using quad::Q;
using M = quad::Mat2<Q>;

double relation_error(const std::vector<M>& g, const Word& relation) {
  M P = M::identity();
  for (int l : relation) {
    const M& m = g[static_cast<std::size_t>(std::abs(l) - 1)];
    P = P * (l > 0 ? m : m.inverse_det1());
  }
  Q plus = 0, minus = 0;
  for (const auto& [z, one] : {std::pair{P.a, 1}, {P.b, 0}, {P.c, 0}, {P.d, 1}}) {
    plus = std::max(plus, std::abs(z - std::complex<Q>(Q(one))));
    minus = std::max(minus, std::abs(z + std::complex<Q>(Q(one))));
  }
  return static_cast<double>(std::min(plus, minus));
}

std::complex<double> to_double(const std::complex<Q>& z) {
  return {static_cast<double>(z.real()), static_cast<double>(z.imag())};
}

}  // namespace

std::optional<Binary128Generators> binary128_loop_generators(const SurfaceMesh& tri,
                                                             const FlowResult& flow,
                                                             const HomologyBasis& basis,
                                                             const Word& relation) {
  PolishedMetricQuad pq;
  try {
    pq = polish_hyperbolic_metric_quad(
        tri, flow.structure, flow.u,
        VertexData<double>(static_cast<std::size_t>(tri.num_vertices()), 0.0));
  } catch (const InvalidInput&) {
    return std::nullopt;
  }
  const layout_detail::Developer<Q, Q> developer{tri, pq.lengths};
  std::vector<M> x;
  try {
    for (const auto& loop : basis.loops) x.push_back(developer.holonomy(basis.root, loop));
  } catch (const InvalidInput&) {
    return std::nullopt;
  }
  Binary128Generators out;
  out.relation_error = relation_error(x, relation);
  out.curvature_error = static_cast<double>(pq.max_error);
  std::vector<M> rounded;
  for (const M& m : x) {
    Mobius g;
    g << to_double(m.a), to_double(m.b), to_double(m.c), to_double(m.d);
    out.generators.push_back(g);
    auto back = [](std::complex<double> z) { return std::complex<Q>(Q(z.real()), Q(z.imag())); };
    rounded.push_back({back(g(0, 0)), back(g(0, 1)), back(g(1, 0)), back(g(1, 1))});
    std::array<std::string, 8> digits;
    const std::complex<Q> entries[4] = {m.a, m.b, m.c, m.d};
    for (std::size_t k = 0; k < 8; ++k) {
      char buffer[64];
      const Q part = k % 2 == 0 ? entries[k / 2].real() : entries[k / 2].imag();
      quadmath_snprintf(buffer, sizeof buffer, "%.36Qg", part.v);
      digits[k] = buffer;
    }
    out.digits.push_back(digits);
  }
  out.relation_error_rounded = relation_error(rounded, relation);
  return out;
}

}  // namespace ricci::maps_detail
