// One conformal map job, shared by the front ends (`ricci map`, `ricci batch`, the Python
// module): the target chosen from the topology, the library map run, and the report of
// DESIGN.md section 6 (status, topology, distortion, the target's invariants) assembled. No file
// is written here, and nothing printed.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/maps/conformal_map.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/triangle_mesh.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::app {

struct MapArgs {
  std::string mesh, to = "auto", corners, out, domain_out, report, disk_method = "punctured",
                    sphere_method = "punctured", cones, svg, png;
  int center = -1, boundary_vertex = -1, outer = -1, max_iter = 100, copies = 0, checks = 16;
  double tol = 1e-10;
  bool no_flips = false, progress = false, quiet = false;
  bool silent = false;  // nothing on stdout or stderr (batch runs)
  // Build MapOutcome::domain (torus copies, hyperbolic tiles: for a 1.57M-face genus-2 map the
  // tiles take 0.9 s). The CLI wants it only with --domain-out.
  bool domain = true;
};

struct MapOutcome {
  bool converged = false;
  bool clean = false;  // converged, no flipped or crowded face, relation holds, image available
  int exit_code = 1;   // 0 when clean
  std::string status, message;
  nlohmann::json report;  // the --report document
  ConformalMap map;       // image points and distortion
  std::optional<TriangleMesh> domain;  // the --domain-out mesh when the target has its own
};

// Precondition: args.tol > 0. Throws InvalidInput / TopologyError for a mesh or options the
// target cannot take (naming the defect), IOError for an unreadable --cones file.
MapOutcome compute_map(const TriangleMesh& mesh, const MapArgs& args,
                       const std::function<void(const FlowProgress&)>& progress = {});
// The same, letting go of mesh.triangles while the map runs: once the halfedge mesh holds the
// connectivity the face list is freed (12 bytes per face less at the flow's peak) and rebuilt
// from it, equal to the input's, before the call returns or throws (if memory runs out while it
// throws, the list stays empty). The positions are read throughout.
MapOutcome compute_map_releasing_faces(
    TriangleMesh& mesh, const MapArgs& args,
    const std::function<void(const FlowProgress&)>& progress = {});

// The start metric the front ends give ricci_flow for input positions: the Euclidean lengths,
// converted by initial_lengths() where ricci_flow does not convert them itself (it does for H2
// and closed S2 flows without fixed vertices).
EdgeData<double> flow_start_lengths(const SurfaceMesh& mesh, const EdgeData<double>& euclidean,
                                    Geometry geometry, const CurvatureTargets& targets);

// The `ricci info --json` document of a mesh (topology, defect counts and elements), without the
// file's own fields (format, input faces, reader notes).
nlohmann::json info_json(const TopologySummary& t, const ValidationReport& r);

// {vertices, faces, edges, components, boundaries, genus, euler} of a manifold mesh.
nlohmann::json topology_json(const SurfaceMesh& mesh);

}  // namespace ricci::app
