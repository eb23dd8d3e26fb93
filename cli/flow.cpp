#include <fmt/format.h>

#include "commands.hpp"
#include "map_job.hpp"
#include "output.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::cli {
namespace {

struct FlowArgs {
  std::string mesh, scheme = "yamabe", geometry = "euclidean", target = "uniform";
  std::string metric_out, report;
  bool fixed_boundary = false, no_flips = false, progress = false, quiet = false;
  double tol = 1e-10;
  int max_iter = 100;
};

std::string metric_text(const FlowResult& r, Geometry g) {
  std::string out = fmt::format("# geometry {}\n", to_string(g));
  const SurfaceMesh& m = r.triangulation;
  for (Face f : m.faces()) {
    const Halfedge h0 = m.halfedge(f), h1 = m.next(h0), h2 = m.next(h1);
    out += fmt::format("{} {} {} {:.17g} {:.17g} {:.17g}\n", m.tail(h0).idx, m.tail(h1).idx,
                       m.tail(h2).idx, r.lengths[SurfaceMesh::edge(h0)],
                       r.lengths[SurfaceMesh::edge(h1)], r.lengths[SurfaceMesh::edge(h2)]);
  }
  return out;
}

}  // namespace

Action add_flow(CLI::App& app) {
  auto a = std::make_shared<FlowArgs>();
  app.add_option("MESH", a->mesh, "Mesh file")->required();
  app.add_option("--scheme", a->scheme,
                 "yamabe|tangential|thurston|inversive|virtual|mixed (default yamabe)");
  app.add_option("--geometry", a->geometry, "euclidean|hyperbolic|spherical (default euclidean)");
  app.add_option(
      "--target", a->target,
      "uniform (2 pi chi / |V|), flat (0 inside), or a file of `vertex curvature` lines");
  app.add_flag("--fixed-boundary", a->fixed_boundary, "Hold u = 0 on the boundary");
  app.add_option("--tol", a->tol, "Stop when max |Kbar - K| < tol (default 1e-10)");
  app.add_option("--max-iter", a->max_iter, "Maximum Newton steps (default 100)");
  app.add_flag("--no-flips", a->no_flips, "Keep the input triangulation (no Delaunay flips)");
  app.add_option("--metric-out", a->metric_out, "Write the final metric: `i j k l_ij l_jk l_ki`");
  app.add_option("--report", a->report, "Write a JSON report");
  app.add_flag("--progress", a->progress, "Show Newton steps on stderr even when not a terminal");
  app.add_flag("--quiet", a->quiet, "No progress output");
  return [a]() {
    const Geometry geometry = geometry_from_string(a->geometry);
    const Scheme scheme = scheme_from_string(a->scheme);
    if (!(a->tol > 0)) throw InvalidInput(fmt::format("--tol must be positive, not {}", a->tol));
    if (a->max_iter < 0) throw InvalidInput("--max-iter must not be negative");
    const ReadResult file = read_mesh(a->mesh);
    const SurfaceMesh mesh = manifold_mesh(file.mesh, "ricci flow");

    CurvatureTargets targets;
    if (a->target == "uniform")
      targets = uniform_targets(mesh);
    else if (a->target == "flat")
      targets = flat_targets(mesh, a->fixed_boundary);
    else
      targets = targets_from_file(mesh, a->target, a->fixed_boundary);
    if (a->target == "uniform" && a->fixed_boundary)
      throw InvalidInput("--fixed-boundary goes with --target flat or a target file");

    const EdgeData<double> lengths =
        app::flow_start_lengths(mesh, edge_lengths(mesh, file.mesh.positions), geometry, targets);

    FlowOptions options;
    options.tolerance = a->tol;
    options.max_iterations = a->max_iter;
    options.delaunay_flips = !a->no_flips;
    options.progress = progress_printer("flow", a->progress, a->quiet);
    const FlowResult r = ricci_flow(mesh, lengths, geometry, scheme, targets, options);

    if (!a->report.empty()) {
      nlohmann::json j;
      j["status"] = to_string(r.status);
      if (!r.message.empty()) j["message"] = r.message;
      j["scheme"] = to_string(scheme);
      j["geometry"] = to_string(geometry);
      j["topology"] = topology_json(mesh);
      j["max_curvature_error"] = r.max_curvature_error;
      j["newton_iterations"] = r.newton_iterations;
      j["factorizations"] = r.factorizations;
      j["cg_iterations"] = r.krylov_iterations;
      j["precision"] = r.precision;
      if (!r.precision_note.empty()) j["precision_note"] = r.precision_note;
      j["flips"] = r.flips;
      j["seconds"] = r.seconds;
      j["seconds_by_phase"] = {{"assembly", r.seconds_assembly},
                               {"factorization", r.seconds_factorization},
                               {"solve", r.seconds_solve},
                               {"line_search", r.seconds_line_search}};
      j["area"] = r.area;
      j["gauss_bonnet_error"] = r.gauss_bonnet_error;
      j["residual_history"] = r.residual_history;
      j["changed_edges"] = r.changed_edges;
      write_file_atomic(a->report, j.dump(2) + "\n");
    }
    if (r.status != FlowStatus::converged) {
      fmt::print(stderr, "ricci flow: {}: {}\n", to_string(r.status), r.message);
      return 1;
    }
    if (!a->metric_out.empty()) write_file_atomic(a->metric_out, metric_text(r, geometry));
    if (!a->quiet)
      fmt::print("converged: max |Kbar - K| = {:.3e} in {} Newton steps, {} flips, {:.3f} s\n",
                 r.max_curvature_error, r.newton_iterations, r.flips, r.seconds);
    return 0;
  };
}

}  // namespace ricci::cli
