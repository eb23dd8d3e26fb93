// Flat metrics with prescribed cone singularities ("affine structures with singularities" in the
// seeds; Gu, Luo, Yau; Jin, Kim, Luo, Gu, "Discrete surface Ricci flow", 2008, section 5), laid
// out in the plane after cutting through the cones.
//
// Targets: Kbar_v = 2 pi - theta_v at each cone v (theta_v its cone angle), 0 at every other
// interior vertex; on a boundary the rest of 2 pi chi is spread evenly over the boundary vertices
// (constant geodesic curvature). Gauss-Bonnet then demands, on a closed surface,
//     sum_v (2 pi - theta_v) = 2 pi chi,
// and the cone set is refused, naming the sum, when it fails (1e-9 relative).
// Cut graph: the homology loops of a closed surface (topology/homology.hpp; none for a sphere),
// joined by shortest paths to each cone in turn (greedy Steiner tree; for a disk, the cones are
// joined to the boundary). Cutting along it leaves a disk on which the flat metric develops into
// the plane in one piece (layout/flat_layout.hpp); around each cone the laid-out corner angles
// sum to its cone angle.
#pragma once

#include <utility>
#include <vector>

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

struct Cone {
  int vertex = 0;
  double angle = 0;  // radians, > 0
};

struct ConeMap : ConformalMap {
  EdgeData<char> cut;                // on the input triangulation (empty if flips were needed)
  std::vector<double> laid_out;      // per cone: the sum of its corner angles in the layout
  double max_cone_error = 0;         // max |laid_out - angle|
};

// Preconditions: one component; a closed surface of any genus or a topological disk; cone
// vertices distinct and interior, angles positive, Gauss-Bonnet on closed surfaces. Throws
// InvalidInput / TopologyError naming the defect. corner_uv: the layout of the cut surface when
// the flow converged on the input triangulation (with flips the UVs are not computed: message).
ConeMap map_with_cones(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                       const std::vector<Cone>& cones, const MapOptions& options = {});

// Reads lines "vertex angle" (angle in radians; '#' starts a comment). Throws FormatError naming
// the file and line.
std::vector<Cone> read_cones(const std::string& path);

}  // namespace ricci
