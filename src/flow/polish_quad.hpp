// Internal: the polish of flow/polish_metric.hpp in binary128, for metrics whose holonomies
// must hold beyond long double (layout/quad.hpp).
#pragma once

#include <vector>

#include "../layout/quad.hpp"
#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

struct PolishedMetricQuad {
  EdgeData<quad::Q> lengths;
  std::vector<quad::Q> u;
  quad::Q initial_error = 0;  // max |K - Kbar| at the given u, evaluated in binary128
  quad::Q max_error = 0;      // after polishing
  int steps = 0;
};

// As polish_hyperbolic_metric, with the residual in binary128.
PolishedMetricQuad polish_hyperbolic_metric_quad(const SurfaceMesh& mesh,
                                                 const ConformalStructure& cs,
                                                 const VertexData<double>& u,
                                                 const VertexData<double>& target,
                                                 int max_steps = 12);

}  // namespace ricci
