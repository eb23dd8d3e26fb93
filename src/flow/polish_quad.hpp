// Internal: the polish of flow/polish_metric.hpp in binary128 and in 384 bits, for metrics whose
// holonomies must hold beyond long double (layout/quad.hpp, layout/mpfr.hpp).
#pragma once

#include <vector>

#include "../layout/mpfr.hpp"
#include "../layout/quad.hpp"
#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

struct PolishedMetricQuad {
  EdgeData<quad::Q> lengths;
  std::vector<quad::Q> u;
  quad::Q initial_error = 0;  // max |K - Kbar| at the given u, evaluated in binary128
  quad::Q max_error = 0;      // after polishing
  int steps = 0;
  int krylov_iterations = 0;
};

// As polish_hyperbolic_metric, with the residual in binary128.
PolishedMetricQuad polish_hyperbolic_metric_quad(const SurfaceMesh& mesh,
                                                 const ConformalStructure& cs,
                                                 const VertexData<double>& u,
                                                 const VertexData<double>& target,
                                                 int max_steps = 12);

struct PolishedMetricMP {
  EdgeData<mp::Real> lengths;
  std::vector<mp::Real> u;
  mp::Real initial_error = 0;
  mp::Real max_error = 0;
  int steps = 0;
  int krylov_iterations = 0;
};

// As polish_hyperbolic_metric, with the residual in 384 bits (about 1e-113 at best), from u or,
// when given, from a start already polished (e.g. in binary128: fewer steps in 384 bits).
PolishedMetricMP polish_hyperbolic_metric_mp(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                             const VertexData<double>& u,
                                             const VertexData<double>& target, int max_steps = 24,
                                             const std::vector<mp::Real>* start = nullptr);

}  // namespace ricci
