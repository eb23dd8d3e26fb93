// Internal: the precondition the topology algorithms on closed surfaces share.
#pragma once

#include <fmt/format.h>

#include "ricci/error.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci::topology_detail {

// Throws TopologyError, prefixed by `who`, unless the mesh is one component without boundary.
inline void require_closed_surface(const SurfaceMesh& mesh, const char* who) {
  int components = 0;
  mesh.vertex_components(&components);
  if (components != 1 || mesh.num_boundary_loops() != 0)
    throw TopologyError(
        fmt::format("{}: needs one closed surface, got {} component(s) with {} boundary loops", who,
                    components, mesh.num_boundary_loops()));
}

}  // namespace ricci::topology_detail
