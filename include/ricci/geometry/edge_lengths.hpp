// Edge lengths of a mesh embedded in R^3: the usual source of an intrinsic metric.
#pragma once

#include <span>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

// Euclidean length of every edge; positions indexed by vertex. Throws InvalidInput if positions
// has fewer entries than the mesh has vertices.
EdgeData<double> edge_lengths(const SurfaceMesh& mesh, std::span<const Vec3> positions);

}  // namespace ricci
