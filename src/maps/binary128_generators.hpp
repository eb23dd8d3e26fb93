// Internal: the loop generators of a closed hyperbolic surface recomputed in binary128
// (layout/quad.hpp), for surfaces whose relation amplifies rounding beyond what long double
// holds (adis16480: its loop polygon spans about 28 hyperbolic units, so by about e^28).
//
// The converged flow's metric is polished with the residual in binary128
// (flow/polish_quad.hpp), each loop's holonomy developed face by face in binary128
// (layout/developer.hpp), and the relation evaluated in binary128 from those matrices, and
// again from the same matrices rounded to double (what the report's double entries can show).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ricci/flow/ricci_flow.hpp"
#include "ricci/layout/hyperbolic_layout.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/surface_word.hpp"

namespace ricci::maps_detail {

struct Binary128Generators {
  std::vector<Mobius> generators;                 // rounded to double
  std::vector<std::array<std::string, 8>> digits;  // 36 digits: re, im of a, b, c, d
  double relation_error = 0;          // distance of the relation from +-1, in binary128
  double relation_error_rounded = 0;  // the same from the generators rounded to double
  double curvature_error = 0;         // max |K| after the binary128 polish
};

// nullopt when a face valid in double is no hyperbolic triangle in binary128.
std::optional<Binary128Generators> binary128_loop_generators(const SurfaceMesh& tri,
                                                             const FlowResult& flow,
                                                             const HomologyBasis& basis,
                                                             const Word& relation);

}  // namespace ricci::maps_detail
