// Shared by the hyperbolic tests: the double torus of tests/data uniformized (H2 vertex scaling,
// K = 0, no flips, max |K| < 1e-12), computed once per test program.
#pragma once

#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci::test {

struct Uniformized {
  SurfaceMesh mesh;
  FlowResult flow;
};

// A closed mesh of genus >= 2 uniformized in H2 (vertex scaling, K = 0, max |K| < 1e-12).
inline Uniformized hyperbolic_uniformization(const TriangleMesh& t, bool flips) {
  Uniformized out{SurfaceMesh(t), {}};
  FlowOptions fo;
  fo.delaunay_flips = flips;
  fo.tolerance = 1e-12;
  out.flow = ricci_flow(out.mesh, edge_lengths(out.mesh, t.positions), Geometry::hyperbolic,
                        Scheme::yamabe, flat_targets(out.mesh, false), fo);
  return out;
}

inline const Uniformized& uniformized_double_torus() {
  static const Uniformized u =
      hyperbolic_uniformization(read_mesh(data_dir() / "double-torus.obj").mesh, false);
  return u;
}

}  // namespace ricci::test
