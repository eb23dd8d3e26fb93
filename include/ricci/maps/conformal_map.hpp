// What every canonical conformal map returns, and the options they share.
//
// The maps solve for a flat metric with the right curvatures by the Ricci flow (vertex scaling,
// E2) and lay it out in the plane. They first try the input triangulation (the exact discrete
// conformal solution, when it exists, keeps every input face straight and positively oriented);
// if the flow cannot reach its target there, they redo it with Ptolemy flips, take the vertex
// images from the layout of the flipped triangulation and draw the input faces straight between
// them. Input faces that come out inverted in that drawing are repaired locally (ears reflected
// into their hole, nearby interior vertices moved to convex combinations of their neighbours,
// layout/untangle.hpp); `distortion` and its flipped_faces describe the final drawing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ricci/flow/ricci_flow.hpp"
#include "ricci/quality/distortion.hpp"

namespace ricci {

struct MapOptions {
  double tolerance = 1e-10;  // on max |Kbar - K| (and boundary-shape iterations, where any)
  int max_iterations = 100;  // Newton steps per flow
  bool allow_flips = true;   // fall back to Delaunay flips when the input triangulation fails
  std::function<void(const FlowProgress&)> progress;
};

struct ConformalMap {
  std::string target;  // "disk", "rectangle", ...
  FlowStatus status = FlowStatus::max_iterations;
  std::string message;          // why not converged, with element indices
  std::vector<Vec2> vertex_uv;  // image of each input vertex ((0, 0) for unreferenced ones)
  std::vector<Vec2> corner_uv;  // 3 per input face, in face order
  Distortion distortion;
  double max_curvature_error = 0;
  int newton_iterations = 0;  // over all flows the map ran
  int flips = 0;
  bool used_flips = false;   // the input triangulation alone did not reach the target
  // Repairs of the straight drawing (layout/untangle.hpp) when flips left input faces inverted:
  // interior vertices moved to convex combinations, ear tips reflected into their hole.
  int untangled_vertices = 0;
  std::vector<int> ear_tips;  // off their circle by twice the sagitta of the ear's chord
  // Faces whose image is smaller than 1e-10 of the domain (the map crowds them below what double
  // precision resolves); the maps report them rather than a meaningless distortion.
  std::vector<int> crowded_faces;
  // A disk map that failed because it crowds: the boundary vertices whose harmonic measure from
  // the centre is below what double precision resolves (disk_map.hpp); 0 otherwise.
  int crowded_boundary_vertices = 0;
  int outer_iterations = 0;  // boundary-shape iterations (disk), else 1
  double seconds = 0;
  // Of those seconds, the flows' (failed attempts included); the rest is layout and measuring.
  double seconds_flow = 0;
  int factorizations = 0, krylov_iterations = 0;  // over all flows (ricci_flow.hpp)
  // seconds_flow split as FlowResult splits it (assembly, factorization, solve, line search);
  // the rest of seconds_flow is each flow's set-up and final evaluation.
  double flow_assembly_s = 0, flow_factorization_s = 0, flow_solve_s = 0, flow_line_search_s = 0;
  std::string flow_precision = "double";          // the final flow's (FlowResult::precision)
  std::string precision_note;
  std::optional<double> modulus;  // the conformal module, where the target has one
};

}  // namespace ricci
