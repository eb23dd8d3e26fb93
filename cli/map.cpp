#include <fmt/format.h>

#include <complex>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.hpp"
#include "map_run.hpp"
#include "output.hpp"
#include "ricci/error.hpp"
#include "ricci/maps/annulus_map.hpp"
#include "ricci/maps/circle_domain_map.hpp"
#include "ricci/maps/cone_map.hpp"
#include "ricci/maps/disk_map.hpp"
#include "ricci/maps/hyperbolic_map.hpp"
#include "ricci/render/checkerboard.hpp"
#include "ricci/render/domain_svg.hpp"
#include "ricci/maps/sphere_map.hpp"
#include "ricci/maps/torus_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::cli {
namespace {


std::array<int, 4> parse_corners(const std::string& text) {
  std::array<int, 4> c{};
  std::stringstream ss(text);
  std::string item;
  int k = 0;
  while (std::getline(ss, item, ',')) {
    if (k == 4) break;
    try {
      std::size_t used = 0;
      c[k] = std::stoi(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InvalidInput(fmt::format("--corners: '{}' is not a vertex index", item));
    }
    ++k;
  }
  if (k != 4 || std::getline(ss, item))
    throw InvalidInput(fmt::format("--corners takes four vertex indices a,b,c,d, not '{}'", text));
  return c;
}

// The fundamental domain of a torus map as a mesh in the plane: one vertex per distinct (input
// vertex, lattice offset) among the corners, repeated over copies x copies translates by
// i + j tau_reduced.
TriangleMesh torus_domain(const TorusMap& map, const SurfaceMesh& mesh, int copies) {
  std::map<std::tuple<int, int, int>, int> index;
  TriangleMesh one;
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k);
      const auto key = std::tuple{vs[k].idx, map.corner_offset[c][0], map.corner_offset[c][1]};
      auto [it, fresh] = index.emplace(key, one.num_vertices());
      if (fresh) one.positions.emplace_back(map.corner_uv[c].x(), map.corner_uv[c].y(), 0.0);
      t[k] = it->second;
    }
    one.triangles.push_back(t);
  }
  TriangleMesh out;
  for (int i = 0; i < copies; ++i)
    for (int j = 0; j < copies; ++j) {
      const std::complex<double> shift = double(i) * map.deck1 + double(j) * map.deck2;
      const int base = out.num_vertices();
      for (const Vec3& p : one.positions)
        out.positions.emplace_back(p.x() + shift.real(), p.y() + shift.imag(), 0.0);
      for (const Triangle& t : one.triangles)
        out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
  return out;
}

// The fundamental domain of a hyperbolic map in the Poincare disk (corners of one vertex with
// equal images welded) and its images under every reduced word of length <= depth in the
// generators.
TriangleMesh hyperbolic_domain(const HyperbolicMap& map, const SurfaceMesh& mesh, int depth) {
  std::map<std::tuple<int, double, double>, int> index;
  TriangleMesh one;
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = map.corner_uv[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k)];
      auto [it, fresh] = index.emplace(std::tuple{vs[k].idx, p.x(), p.y()}, one.num_vertices());
      if (fresh) one.positions.emplace_back(p.x(), p.y(), 0.0);
      t[k] = it->second;
    }
    one.triangles.push_back(t);
  }
  std::vector<Mobius> letters;
  for (const Mobius& g : map.generators) {
    letters.push_back(g);
    letters.push_back(inverse_det1(g));
  }
  // Breadth-first over reduced words: (element, last letter).
  std::vector<std::pair<Mobius, int>> level{{Mobius::Identity(), -1}}, all = level;
  for (int d = 1; d <= depth; ++d) {
    std::vector<std::pair<Mobius, int>> next;
    for (const auto& [m, last] : level)
      for (int l = 0; l < static_cast<int>(letters.size()); ++l)
        if (last < 0 || l != (last ^ 1)) next.emplace_back(m * letters[static_cast<std::size_t>(l)], l);
    all.insert(all.end(), next.begin(), next.end());
    level = std::move(next);
  }
  TriangleMesh out;
  for (const auto& [m, last] : all) {
    const int base = out.num_vertices();
    for (const Vec3& p : one.positions) {
      const std::complex<double> z = act(m, {p.x(), p.y()});
      out.positions.emplace_back(z.real(), z.imag(), 0.0);
    }
    for (const Triangle& t : one.triangles)
      out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  return out;
}

}  // namespace

int run_map(const MapArgs& args, nlohmann::json* report_out) {
  const MapArgs* a = &args;
  if (!a->out.empty() && writable_format(a->out) != MeshFormat::obj)
    throw FormatError(fmt::format("{}: -o writes texture coordinates, which need .obj", a->out));
  if (!a->domain_out.empty()) writable_format(a->domain_out);
  if (!(a->tol > 0)) throw InvalidInput(fmt::format("--tol must be positive, not {}", a->tol));
  const ReadResult file = read_mesh(a->mesh);
  require_manifold(validate_mesh(file.mesh), "ricci map");
  const SurfaceMesh mesh(file.mesh);

  std::string to = a->to;
  if (!a->cones.empty()) {
    if (to != "auto" && to != "cones")
      throw InvalidInput(fmt::format("--cones makes a flat cone metric; it does not go with --to {}", to));
    to = "cones";
  }
  if (to == "auto") {
    const TopologySummary t = summarize_topology(file.mesh);
    if (t.components != 1)
      throw TopologyError(fmt::format(
          "ricci map: the mesh has {} components; map them one by one", t.components));
    const auto& c = t.per_component[0];
    if (c.genus == 0 && c.boundaries == 0)
      to = "sphere";
    else if (c.genus == 0 && c.boundaries == 1)
      to = "disk";
    else if (c.genus == 0 && c.boundaries == 2)
      to = "annulus";
    else if (c.genus == 0 && c.boundaries >= 3)
      to = "circle-domain";
    else if (c.genus == 1)
      to = "torus";  // with holes: a flat torus with round holes
    else if (c.genus >= 2)
      to = "hyperbolic";  // with boundaries through the double: geodesic boundaries
    else
      throw InvalidInput(fmt::format(
          "ricci map --to auto: {} is not supported yet (so far: genus 0 with boundary, and "
          "closed genus 1)",
          topology_name(static_cast<int>(c.genus), c.boundaries)));
  }
  MapOptions mo;
  mo.tolerance = a->tol;
  mo.max_iterations = a->max_iter;
  mo.allow_flips = !a->no_flips;
  mo.progress = progress_printer("map", a->progress, a->quiet || a->silent);
  ConformalMap map;
  // Target-specific invariants (merged into the report once the map converged) and, for maps
  // with a cut, the domain mesh (else the input connectivity at the vertex images).
  nlohmann::json invariants = nlohmann::json::object();
  std::optional<TriangleMesh> domain;
  std::string relation_problem;  // hyperbolic: a group relation that does not hold
  if (to == "circle-domain") {
    CircleDomainOptions cd;
    static_cast<MapOptions&>(cd) = mo;
    cd.outer = a->outer;
    const CircleDomainMap cm = map_to_circle_domain(mesh, file.mesh.positions, cd);
    nlohmann::json circles = nlohmann::json::array();
    for (const Circle& c : cm.circles)
      circles.push_back({{"center", {c.center.x(), c.center.y()}},
                         {"radius", c.radius},
                         {"boundary", c.boundary}});
    invariants["circles"] = circles;
    map = cm;
  } else if (to == "annulus") {
    AnnulusMapOptions am;
    static_cast<MapOptions&>(am) = mo;
    am.outer = a->outer;
    const AnnulusMap an = map_to_annulus(mesh, file.mesh.positions, am);
    invariants["inner_radius"] = an.inner_radius;
    map = an;
  } else if (to == "disk") {
    DiskMapOptions dm;
    static_cast<MapOptions&>(dm) = mo;
    dm.center = a->center;
    dm.boundary_vertex = a->boundary_vertex;
    dm.method = a->disk_method == "inscribed" ? DiskMethod::inscribed_polygon
                                              : DiskMethod::punctured_annulus;
    map = map_to_disk(mesh, file.mesh.positions, dm);
  } else if (to == "rectangle") {
    if (a->corners.empty()) throw InvalidInput("--to rectangle needs --corners a,b,c,d");
    map = map_to_rectangle(mesh, file.mesh.positions, parse_corners(a->corners), mo);
  } else if (to == "sphere") {
    SphereMapOptions sm;
    static_cast<MapOptions&>(sm) = mo;
    const SphereMap sp = map_to_sphere(mesh, file.mesh.positions, sm);
    invariants["centroid"] = {sp.centroid.x(), sp.centroid.y(), sp.centroid.z()};
    invariants["sphere_method"] = to_string(sp.method);
    if (sp.pole >= 0) invariants["pole"] = sp.pole;
    invariants["centering_iterations"] = sp.centering_iterations;
    invariants["layout_mismatch"] = sp.layout_mismatch;
    if (sp.status == FlowStatus::converged) {
      domain = file.mesh;  // vertex i of the image is input vertex i, on the unit sphere
      domain->positions = sp.vertex_sphere;
    }
    map = sp;
  } else if (to == "torus") {
    const TorusMap tm = map_to_torus(mesh, file.mesh.positions, mo);
    auto cx = [](std::complex<double> z) { return nlohmann::json{z.real(), z.imag()}; };
    invariants["periods"] = {cx(tm.period1), cx(tm.period2)};
    invariants["tau"] = cx(tm.tau);
    invariants["tau_reduced"] = cx(tm.tau_reduced);
    invariants["deck_translations"] = {cx(tm.deck1), cx(tm.deck2)};
    if (!tm.holes.empty()) {
      nlohmann::json circles = nlohmann::json::array();
      for (const Circle& c : tm.holes)
        circles.push_back({{"center", {c.center.x(), c.center.y()}},
                           {"radius", c.radius},
                           {"boundary", c.boundary}});
      invariants["circles"] = circles;
    }
    if (tm.status == FlowStatus::converged) domain = torus_domain(tm, mesh, std::max(1, a->copies));
    map = tm;
  } else if (to == "cones") {
    if (a->cones.empty()) throw InvalidInput("--to cones needs --cones FILE");
    const std::vector<Cone> cones = read_cones(a->cones);
    const ConeMap cm = map_with_cones(mesh, file.mesh.positions, cones, mo);
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < cones.size(); ++i)
      list.push_back({{"vertex", cones[i].vertex},
                      {"angle", cones[i].angle},
                      {"laid_out", i < cm.laid_out.size() ? cm.laid_out[i] : 0.0}});
    invariants["cones"] = list;
    invariants["max_cone_error"] = cm.max_cone_error;
    map = cm;
  } else if (to == "hyperbolic") {
    const HyperbolicMap hm = map_to_hyperbolic(mesh, file.mesh.positions, mo);
    nlohmann::json gens = nlohmann::json::array();
    auto cx = [](std::complex<double> z) { return nlohmann::json{z.real(), z.imag()}; };
    for (const Mobius& g : hm.generators)
      gens.push_back({{cx(g(0, 0)), cx(g(0, 1))}, {cx(g(1, 0)), cx(g(1, 1))}});
    invariants["fuchsian_generators"] = gens;
    invariants["relation_error"] = hm.relation_error;
    invariants["canonical_generators"] = hm.canonical;
    if (!hm.canonical) invariants["canonical_relation_error"] = hm.canonical_relation_error;
    if (!hm.polygon.empty()) {
      nlohmann::json poly = nlohmann::json::array();
      for (const Vec2& p : hm.polygon) poly.push_back({p.x(), p.y()});
      invariants["fundamental_polygon"] = poly;
      invariants["polygon_angle_sum"] = hm.polygon_angle_sum;
      nlohmann::json pairings = nlohmann::json::array();
      for (std::size_t k = 0; k < hm.polygon_pairings.size(); ++k) {
        const Mobius& t = hm.polygon_pairings[k];
        pairings.push_back({{"side", k},
                            {"glued_to", hm.polygon_partner[k]},
                            {"isometry", {{cx(t(0, 0)), cx(t(0, 1))}, {cx(t(1, 0)), cx(t(1, 1))}}}});
      }
      invariants["side_pairings"] = pairings;
    }
    invariants["domain"] = hm.domain;
    if (!hm.canonical) invariants["relation"] = hm.relation;
    if (hm.status == FlowStatus::converged && hm.relation_error > 1e-8)
      relation_problem = fmt::format(
          "the Fuchsian relation holds only to {:.3g} (holonomies along long loops amplify "
          "rounding); the generators are unreliable",
          hm.relation_error);
    invariants["hyperbolic_area"] = hm.hyperbolic_area;
    invariants["systole"] = hm.systole;
    invariants["genus"] = hm.genus;
    invariants["domain_sides"] = hm.domain_sides;
    if (hm.doubled) {
      invariants["doubled"] = true;
      invariants["boundary_lengths"] = hm.boundary_lengths;
    }
    if (hm.status == FlowStatus::converged)
      domain = hyperbolic_domain(hm, mesh, std::min(a->copies, 3));
    map = hm;
  } else {
    throw InvalidInput(fmt::format(
        "--to {}: unknown or not yet supported target (supported: auto, disk, rectangle, "
        "annulus, circle-domain, sphere, torus, hyperbolic)",
        to));
  }

  const bool converged = map.status == FlowStatus::converged;
  const bool clean = converged && map.distortion.flipped_faces == 0 &&
                     map.crowded_faces.empty() && relation_problem.empty() &&
                     !map.corner_uv.empty();
  std::string status = to_string(map.status), message = map.message;
  if (converged && map.distortion.flipped_faces > 0) {
    status = "flipped_faces";
    message = fmt::format(
        "{} input faces are flipped in the straight drawing after {} Delaunay flips and the "
        "repair of {} vertices",
        map.distortion.flipped_faces, map.flips,
        map.untangled_vertices + map.ear_tips.size());
  } else if (converged && map.corner_uv.empty()) {
    status = "uv_unavailable";
  } else if (converged && !relation_problem.empty()) {
    status = "relation_error";
    message = relation_problem;
  } else if (converged && !map.crowded_faces.empty()) {
    status = "crowding";
    message = fmt::format(
        "the map crowds {} faces (faces {}) below 1e-10 of the domain's size, where double "
        "precision no longer resolves them: their distortion is meaningless. Another --center, "
        "or cutting the mesh into less elongated pieces, spreads them",
        map.crowded_faces.size(), format_indices(map.crowded_faces));
  }
  if (!a->report.empty() || report_out) {
    nlohmann::json j;
    j["status"] = status;
    if (!message.empty()) j["message"] = message;
    j["target"] = map.target;
    j["topology"] = topology_json(mesh);
    j["max_curvature_error"] = map.max_curvature_error;
    j["newton_iterations"] = map.newton_iterations;
    j["flips"] = map.flips;
    j["used_flips"] = map.used_flips;
    j["untangled_vertices"] = map.untangled_vertices;
    j["ear_tips"] = map.ear_tips;
    j["crowded_faces"] = map.crowded_faces.size();
    j["outer_iterations"] = map.outer_iterations;
    j["seconds"] = map.seconds;
    if (converged)  // a map that did not converge has no image to measure
      j["distortion"] = {{"qc_mean", map.distortion.qc_mean},
                         {"qc_max", map.distortion.qc_max},
                         {"angle_mean", map.distortion.angle_mean},
                         {"angle_max", map.distortion.angle_max},
                         {"log_area_std", map.distortion.log_area_std},
                         {"flipped_faces", map.distortion.flipped_faces}};
    if (map.modulus) j["modulus"] = *map.modulus;
    if (converged) j.update(invariants);
    if (!a->report.empty()) write_file_atomic(a->report, j.dump(2) + "\n");
    if (report_out) *report_out = std::move(j);
  }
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
    }
    SvgOptions so;
    so.edges = mesh.num_faces() <= 200000;
    write_file_atomic(a->svg, domain_svg(mesh, pic, so));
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
  if (!a->quiet && !a->silent) {
    fmt::print(
        "{}: {} in {} Newton steps ({} flips), qc mean {:.4f} max {:.4f}, {} flipped "
        "faces{}, {:.3f} s\n",
        map.target, status, map.newton_iterations, map.flips, map.distortion.qc_mean,
        map.distortion.qc_max, map.distortion.flipped_faces,
        map.modulus ? fmt::format(", modulus {:.12g}", *map.modulus) : std::string(),
        map.seconds);
  }
  return clean ? 0 : 1;
}

Action add_map(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  app.add_option("MESH", a->mesh, "Mesh file")->required();
  app.add_option("--to", a->to,
                 "auto|disk|rectangle|annulus|circle-domain|sphere|torus|hyperbolic (default auto: "
                 "from the topology)");
  app.add_option("--corners", a->corners, "rectangle: four boundary vertices a,b,c,d, ccw");
  app.add_option("--center", a->center, "disk: the vertex mapped to 0");
  app.add_option("--boundary-vertex", a->boundary_vertex, "disk: the boundary vertex mapped to 1");
  app.add_option("--disk-method", a->disk_method,
                 "disk: punctured (one flow on the annulus left by the centre's star; default) or "
                 "inscribed (every face discretely conformal; slower)")
      ->check(CLI::IsMember({"punctured", "inscribed"}));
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
