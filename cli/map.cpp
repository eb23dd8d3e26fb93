#include <fmt/format.h>

#include <chrono>
#include <complex>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.hpp"
#include "map_run.hpp"
#include "output.hpp"
#include "ricci/render/checkerboard.hpp"
#include "ricci/render/domain_svg.hpp"
#include "ricci/error.hpp"
#include "ricci/maps/annulus_map.hpp"
#include "ricci/maps/circle_domain_map.hpp"
#include "ricci/maps/cone_map.hpp"
#include "ricci/maps/disk_map.hpp"
#include "ricci/maps/hyperbolic_map.hpp"
#include "ricci/maps/sphere_map.hpp"
#include "ricci/maps/torus_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::cli {

int run_map(const MapArgs& args, nlohmann::json* report_out) {
  const MapArgs* a = &args;
  if (!a->out.empty() && writable_format(a->out) != MeshFormat::obj)
    throw FormatError(fmt::format("{}: -o writes texture coordinates, which need .obj", a->out));
  if (!a->domain_out.empty()) writable_format(a->domain_out);
  if (!(a->tol > 0)) throw InvalidInput(fmt::format("--tol must be positive, not {}", a->tol));
  const auto read_start = std::chrono::steady_clock::now();
  ReadResult file = read_mesh(a->mesh);
  const double read_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  app::MapArgs job = args;
  job.domain = !args.domain_out.empty();
  app::MapOutcome outcome = app::compute_map_releasing_faces(
      file.mesh, job, progress_printer("map", a->progress, a->quiet || a->silent));
  const ConformalMap& map = outcome.map;
  const nlohmann::json& invariants = outcome.report;
  const bool converged = outcome.converged, clean = outcome.clean;
  const std::string& status = outcome.status;
  const std::string& message = outcome.message;
  std::optional<TriangleMesh>& domain = outcome.domain;
  if (outcome.report.contains("phases_s")) outcome.report["phases_s"]["read"] = read_s;
  // The report goes first (it stays when writing another file fails), and again last with the
  // seconds the other files took.
  auto write_report = [&] {
    if (!a->report.empty()) write_file_atomic(a->report, outcome.report.dump(2) + "\n");
    if (report_out) *report_out = outcome.report;
  };
  write_report();
  const auto output_start = std::chrono::steady_clock::now();
  if (!converged) {
    if (!a->silent) fmt::print(stderr, "ricci map: {}: {}\n", status, message);
    return 1;
  }
  if (!clean && !a->silent) fmt::print(stderr, "ricci map: {}: {}\n", status, message);
  if (!a->out.empty()) {
    WriteOptions w;
    w.corner_uvs = map.corner_uv;
    write_mesh(a->out, file.mesh, w);
  }
  if (!a->domain_out.empty()) {
    if (!domain) {
      domain = file.mesh;
      for (std::size_t v = 0; v < domain->positions.size(); ++v)
        domain->positions[v] = Vec3(map.vertex_uv[v].x(), map.vertex_uv[v].y(), 0.0);
    }
    write_mesh(a->domain_out, *domain);
  }
  if ((!a->svg.empty() || !a->png.empty()) && map.corner_uv.empty() && !a->silent)
    fmt::print(stderr, "ricci map: no image points to draw (--svg, --png skipped)\n");
  if (!a->svg.empty() && !map.corner_uv.empty()) {
    DomainPicture pic;
    pic.corner_uv = map.corner_uv;
    pic.face_qc = map.distortion.face_qc;
    pic.title = fmt::format("{} onto {}", a->mesh, map.target);
    if (map.target == "disk" || map.target == "annulus" || map.target == "hyperbolic" ||
        map.target == "circle_domain" || map.target == "circle-domain")
      pic.circles.push_back({Vec2::Zero(), 1.0});
    if (invariants.contains("inner_radius"))
      pic.circles.push_back({Vec2::Zero(), invariants["inner_radius"].get<double>()});
    if (invariants.contains("circles"))
      for (const auto& c : invariants["circles"])
        pic.circles.push_back({Vec2(c["center"][0].get<double>(), c["center"][1].get<double>()),
                               c["radius"].get<double>()});
    if (invariants.contains("fundamental_polygon")) {
      std::vector<Vec2> poly;
      for (const auto& p : invariants["fundamental_polygon"])
        poly.emplace_back(p[0].get<double>(), p[1].get<double>());
      pic.polygons.push_back(std::move(poly));
      pic.geodesic_polygons = map.target == "hyperbolic";
    }
    SvgOptions so;
    so.edges = file.mesh.num_faces() <= 200000;
    write_file_atomic(a->svg, domain_svg(SurfaceMesh(file.mesh), pic, so));
  }
  if (!a->png.empty() && !map.corner_uv.empty()) {
    CheckerOptions co;
    co.checks_across = a->checks;
    if (invariants.contains("deck_translations")) {  // the UV lattice of a flat torus
      const auto& w = invariants["deck_translations"];
      co.lattice = std::array<Vec2, 2>{Vec2(w[0][0].get<double>(), w[0][1].get<double>()),
                                       Vec2(w[1][0].get<double>(), w[1][1].get<double>())};
    }
    write_png(a->png, render_checkerboard(file.mesh, map.corner_uv, co));
  }
  if (outcome.report.contains("phases_s"))
    outcome.report["phases_s"]["output"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - output_start).count();
  write_report();
  if (!a->quiet && !a->silent) {
    fmt::print(
        "{}: {} in {} Newton steps ({} flips), qc mean {:.4f} max {:.4f}, {} flipped "
        "faces{}, {:.3f} s\n",
        map.target, status, map.newton_iterations, map.flips, map.distortion.qc_mean,
        map.distortion.qc_max, map.distortion.flipped_faces,
        map.modulus ? fmt::format(", modulus {:.12g}", *map.modulus) : std::string(),
        map.seconds);
    if (outcome.report.contains("auto_fallback")) {
      const auto& f = outcome.report["auto_fallback"];
      if (f["used"].get<bool>())
        fmt::print("(--to auto: {}; wrote the free-boundary flattening instead)\n",
                   f["reason"].get<std::string>());
      else
        fmt::print("(--to auto: {}; the free-boundary flattening was tried and not used: {})\n",
                   f["reason"].get<std::string>(), f["not_used_because"].get<std::string>());
    }
  }
  return clean ? 0 : 1;
}

Action add_map(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  app.add_option("MESH", a->mesh, "Mesh file")->required();
  app.add_option("--to", a->to,
                 "auto|disk|rectangle|free-boundary|annulus|circle-domain|sphere|torus|hyperbolic "
                 "(default auto: "
                 "from the topology)");
  app.add_option("--corners", a->corners, "rectangle: four boundary vertices a,b,c,d, ccw");
  app.add_option("--center", a->center, "disk: the vertex mapped to 0");
  app.add_option("--boundary-vertex", a->boundary_vertex, "disk: the boundary vertex mapped to 1");
  app.add_option("--disk-method", a->disk_method,
                 "disk: punctured (one flow on the annulus left by the centre's star; default) or "
                 "inscribed (every face discretely conformal; slower)")
      ->check(CLI::IsMember({"punctured", "inscribed"}));
  app.add_option("--sphere-method", a->sphere_method,
                 "sphere: punctured (one E2 flow on the mesh without a pole's star, lifted by "
                 "stereographic projection; default) or spherical (an S2 flow after an E2 one; "
                 "slower, the same image where both are exact)")
      ->check(CLI::IsMember({"punctured", "spherical"}));
  app.add_option("--outer", a->outer,
                 "annulus, circle-domain: a vertex of the boundary mapped to |z| = 1");
  app.add_option("-o", a->out, "The input mesh with per-corner texture coordinates (.obj)");
  app.add_option("--domain-out", a->domain_out,
                 "The image mesh in the plane (z = 0); on the unit sphere for --to sphere");
  app.add_option("--report", a->report, "Write a JSON report");
  app.add_option("--svg", a->svg,
                 "Draw the domain (faces coloured by the dilatation K, boundary, seams, circles, "
                 "the fundamental polygon, a scale bar) as SVG");
  app.add_option("--png", a->png,
                 "Render the input surface with the map's checkerboard as PNG (square checks: "
                 "conformal)");
  app.add_option("--checks", a->checks, "--png: checks across the domain (default 16)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--cones", a->cones,
                 "Flat metric with cone singularities: a file of lines 'vertex angle' (radians); "
                 "closed surfaces (Gauss-Bonnet checked) and disks");
  app.add_option("--copies", a->copies,
                 "--domain-out holds copies of the fundamental domain: torus, an N x N patch of the "
                 "universal cover (default 1); hyperbolic, its images under the words of length <= N "
                 "(at most 3) in the generators (default 0)")
      ->check(CLI::Range(0, 64));
  app.add_option("--tol", a->tol, "Curvature tolerance (default 1e-10)");
  app.add_option("--max-iter", a->max_iter, "Maximum Newton steps per flow (default 100)");
  app.add_flag("--no-flips", a->no_flips, "Never fall back to Delaunay flips");
  app.add_flag("--progress", a->progress, "Show Newton steps on stderr");
  app.add_flag("--quiet", a->quiet, "No progress output");
  return [a]() { return run_map(*a); };
}

}  // namespace ricci::cli
