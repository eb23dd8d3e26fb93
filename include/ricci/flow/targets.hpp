// Boundary data of a curvature flow: per vertex either a target curvature Kbar_i or a fixed
// conformal factor u_i. Builders for the common choices, and the consistency check that refuses
// impossible targets before any work (DESIGN.md section 3):
//   - a target must be < 2 pi at an interior vertex (cone angle > 0) and < pi on the boundary;
//   - with no fixed u, Gauss-Bonnet fixes the total: sum Kbar_i + e * Area = 2 pi chi, so
//     E2 needs sum Kbar_i = 2 pi chi, H2 needs sum Kbar_i > 2 pi chi (positive area) and S2 needs
//     sum Kbar_i < 2 pi chi.
#pragma once

#include <filesystem>
#include <string>

#include "ricci/geometry/triangle.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct CurvatureTargets {
  VertexData<double> curvature;  // Kbar_i, used where !fixed[i]
  VertexData<char> fixed;        // 1: u_i is held (its curvature is free)
  VertexData<double> fixed_u;    // for fixed vertices: u_i minus its initial value (0 keeps the
                                 // input lengths of the edges between fixed vertices)
};

// 2 pi chi / |V| at every referenced vertex (E2 uniformization of a closed surface).
CurvatureTargets uniform_targets(const SurfaceMesh& mesh);
// 0 at interior vertices. Boundary vertices: with fixed_boundary, u = 0 there (boundary lengths
// kept); otherwise target 2 pi chi / (number of boundary vertices) (constant geodesic curvature,
// e.g. a round boundary for a disk).
CurvatureTargets flat_targets(const SurfaceMesh& mesh, bool fixed_boundary);
// Lines `index curvature` (0-based vertex index; '#' comments); vertices not listed get 0; with
// fixed_boundary, boundary vertices get u = 0 instead. Throws FormatError naming the file and line
// for malformed lines, out-of-range indices, NaN/Inf, and repeated indices.
CurvatureTargets targets_from_file(const SurfaceMesh& mesh, const std::filesystem::path& path,
                                   bool fixed_boundary);

// Throws InvalidInput naming the offending vertices or the Gauss-Bonnet sums when no metric in
// `geometry` can have these targets: in E2 the sum must equal 2 pi chi to
// 1e-11 (1 + |2 pi chi|) + 1e-13 |V| (what the solver can still reach to 1e-10 per vertex); in H2
// and S2 the area it implies must exceed 1e-9 (1 + |2 pi chi|).
void check_targets(const SurfaceMesh& mesh, const CurvatureTargets& targets, Geometry geometry);

}  // namespace ricci
