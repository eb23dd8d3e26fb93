#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <complex>
#include <map>
#include <sstream>
#include <tuple>

#include "map_job.hpp"

#include "ricci/error.hpp"
#include "ricci/maps/annulus_map.hpp"
#include "ricci/maps/circle_domain_map.hpp"
#include "ricci/maps/cone_map.hpp"
#include "ricci/maps/disk_map.hpp"
#include "ricci/maps/free_boundary_map.hpp"
#include "ricci/maps/hyperbolic_map.hpp"
#include "ricci/maps/sphere_map.hpp"
#include "ricci/maps/torus_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::app {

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
  // Generators known only in 384 bits are useless rounded; the loop generators tile as well.
  std::vector<Mobius> letters;
  for (const Mobius& g : map.rounded_generators ? map.loop_generators : map.generators) {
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


namespace {

nlohmann::json pairs_json(const std::vector<std::array<int, 2>>& pairs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : pairs) out.push_back({p[0], p[1]});
  return out;
}

// A whole genus prints as an integer, a fractional one (non-manifold input) as a number.
nlohmann::json genus_json(double g) {
  if (g == static_cast<double>(static_cast<long long>(g))) return static_cast<long long>(g);
  return g;
}

}  // namespace

nlohmann::json info_json(const TopologySummary& t, const ValidationReport& r) {
  nlohmann::json j;
  j["vertices"] = t.vertices;
  j["faces"] = t.faces;
  j["edges"] = t.edges;
  j["components"] = t.components;
  j["boundaries"] = t.boundaries;
  // Non-orientable: no genus (crosscaps instead). A fractional genus flags a non-manifold input,
  // as in ../shared/meshes/INDEX.tsv.
  int crosscaps = 0;
  for (const ComponentSummary& c : t.per_component) crosscaps += c.crosscaps;
  j["genus"] = t.orientable ? genus_json(t.genus) : nlohmann::json(nullptr);
  if (!t.orientable) j["crosscaps"] = crosscaps;
  j["euler"] = t.euler;
  j["nonmanifold_edges"] = r.nonmanifold_edges.size();
  j["nonmanifold_vertices"] = r.nonmanifold_vertices.size();
  j["degenerate_faces"] = r.degenerate_faces.size();
  j["duplicate_vertices"] = r.duplicate_vertices.size();
  // Beyond the contract:
  j["referenced_vertices"] = t.referenced_vertices;
  j["unreferenced_vertices"] = r.unreferenced_vertices.size();
  j["repeated_vertex_faces"] = r.repeated_vertex_faces.size();
  j["duplicate_faces"] = r.duplicate_faces.size();
  j["misoriented_edges"] = r.misoriented_edges.size();
  j["orientable"] = t.orientable;
  j["manifold"] = r.is_manifold();
  j["oriented_manifold"] = r.is_oriented_manifold();
  j["boundary_lengths"] = t.boundary_lengths;
  nlohmann::json comps = nlohmann::json::array();
  for (const ComponentSummary& c : t.per_component) {
    nlohmann::json jc = {{"vertices", c.vertices}, {"edges", c.edges},
                         {"faces", c.faces},       {"boundaries", c.boundaries},
                         {"euler", c.euler},       {"orientable", c.orientable}};
    if (c.orientable)
      jc["genus"] = genus_json(c.genus);
    else
      jc["crosscaps"] = c.crosscaps;
    comps.push_back(jc);
  }
  j["per_component"] = comps;
  nlohmann::json defects;
  defects["nonmanifold_edges"] = pairs_json(r.nonmanifold_edges);
  defects["misoriented_edges"] = pairs_json(r.misoriented_edges);
  defects["nonmanifold_vertices"] = r.nonmanifold_vertices;
  defects["degenerate_faces"] = r.degenerate_faces;
  defects["repeated_vertex_faces"] = r.repeated_vertex_faces;
  defects["duplicate_faces"] = r.duplicate_faces;
  defects["duplicate_vertices"] = r.duplicate_vertices;
  defects["unreferenced_vertices"] = r.unreferenced_vertices;
  j["defect_elements"] = defects;
  return j;
}


EdgeData<double> flow_start_lengths(const SurfaceMesh& mesh, const EdgeData<double>& euclidean,
                                    Geometry geometry, const CurvatureTargets& targets) {
  const bool any_fixed = std::any_of(targets.fixed.raw().begin(), targets.fixed.raw().end(),
                                     [](char f) { return f != 0; });
  const bool converted_inside =
      !any_fixed && (geometry == Geometry::hyperbolic ||
                     (geometry == Geometry::spherical && mesh.num_boundary_loops() == 0));
  return converted_inside ? euclidean : initial_lengths(mesh, euclidean, geometry, targets);
}

nlohmann::json topology_json(const SurfaceMesh& mesh) {
  int components = 0;
  mesh.vertex_components(&components);
  int genus = 0;
  for (const ComponentTopology& c : mesh.component_topology()) genus += c.genus;
  int vertices = 0;
  for (Vertex v : mesh.vertices()) vertices += !mesh.is_isolated(v);
  return {{"vertices", vertices},
          {"faces", mesh.num_faces()},
          {"edges", mesh.num_edges()},
          {"components", components},
          {"boundaries", mesh.num_boundary_loops()},
          {"genus", genus},
          {"euler", mesh.euler_characteristic()}};
}

namespace {

// Adds the cost counters of `other` (a map computed and discarded on the way) to `kept`.
void add_costs(ConformalMap& kept, const ConformalMap& other) {
  kept.seconds += other.seconds;
  kept.seconds_flow += other.seconds_flow;
  kept.newton_iterations += other.newton_iterations;
  kept.factorizations += other.factorizations;
  kept.krylov_iterations += other.krylov_iterations;
  kept.flow_assembly_s += other.flow_assembly_s;
  kept.flow_factorization_s += other.flow_factorization_s;
  kept.flow_solve_s += other.flow_solve_s;
  kept.flow_line_search_s += other.flow_line_search_s;
}

// The free-boundary flattening with its invariants; `overlap` says where the image overlaps
// itself, if it does.
ConformalMap free_boundary(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                           const MapOptions& options, nlohmann::json& invariants,
                           std::string& overlap) {
  const FreeBoundaryMap fb = map_free_boundary(mesh, positions, options);
  invariants["boundary_length"] = fb.boundary_length;
  invariants["area"] = fb.area;
  if (!fb.overlap_checked)
    overlap =
        "the free-boundary flattening could not be checked for self-overlap: its boundary "
        "crowds so that the crossing test ran out of work (boundary_self_crossing)";
  if (fb.overlap) {
    const auto& q = *fb.overlap;
    invariants["overlap_edges"] = {{q[0], q[1]}, {q[2], q[3]}};
    overlap = fmt::format(
        "the free-boundary flattening overlaps itself: its boundary edges {}-{} and {}-{} cross "
        "(the image is not one sheet); a disk map (--to disk), cones (--cones) or a cut into "
        "pieces give an injective map",
        q[0], q[1], q[2], q[3]);
  }
  return fb;
}

// compute_map_releasing_faces: puts the caller's face list back from the halfedge mesh when the
// map throws (restore() does it on the way out otherwise, where a failure may throw).
class FacesBack {
 public:
  FacesBack(TriangleMesh* owner, const SurfaceMesh& mesh) : owner_(owner), mesh_(mesh) {
    if (owner_) std::vector<Triangle>().swap(owner_->triangles);
  }
  void restore() {
    if (owner_) owner_->triangles = mesh_.triangles();
    owner_ = nullptr;
  }
  ~FacesBack() {
    try {
      restore();
    } catch (...) {  // out of memory while unwinding: the face list stays empty
    }
  }
  FacesBack(const FacesBack&) = delete;
  FacesBack& operator=(const FacesBack&) = delete;

 private:
  TriangleMesh* owner_;
  const SurfaceMesh& mesh_;
};

MapOutcome compute_map_impl(const TriangleMesh& input, TriangleMesh* release, const MapArgs& args,
                            const std::function<void(const FlowProgress&)>& progress) {
  const MapArgs* a = &args;
  if (!(a->tol > 0)) throw InvalidInput(fmt::format("--tol must be positive, not {}", a->tol));
  const auto validation_start = std::chrono::steady_clock::now();
  // Not const: the sphere map borrows it (map_to_sphere_lent).
  SurfaceMesh mesh = manifold_mesh(input, "ricci map");
  FacesBack faces_back(release, mesh);  // from here on input.triangles may be empty
  MapOutcome out;

  std::string to = a->to;
  const bool automatic = to == "auto";
  if (!a->cones.empty()) {
    if (to != "auto" && to != "cones")
      throw InvalidInput(fmt::format("--cones makes a flat cone metric; it does not go with --to {}", to));
    to = "cones";
  }
  if (to == "auto") {
    // From the halfedge mesh already built (an oriented manifold here): no second edge table.
    const std::vector<ComponentTopology> t = mesh.component_topology();
    if (t.size() != 1)
      throw TopologyError(
          fmt::format("ricci map: the mesh has {} components; map them one by one", t.size()));
    const ComponentTopology& c = t[0];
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
          "ricci map --to auto: no canonical target for {}",
          topology_name(static_cast<int>(c.genus), c.boundaries)));
  }
  const double validation_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - validation_start).count();
  MapOptions mo;
  mo.tolerance = a->tol;
  mo.max_iterations = a->max_iter;
  mo.allow_flips = !a->no_flips;
  mo.progress = progress;
  ConformalMap map;  // each target's result is moved in (its UVs: 57 MB at 1M faces)
  // Target-specific invariants (merged into the report once the map converged) and, for maps
  // with a cut, the domain mesh (else the input connectivity at the vertex images).
  nlohmann::json invariants = nlohmann::json::object();
  std::optional<TriangleMesh> domain;
  std::string relation_problem;  // hyperbolic: a group relation that does not hold
  std::string flipped_detail;    // hyperbolic: how many are inverted as geodesic triangles
  std::string overlap_problem;   // free boundary: the image overlaps itself
  nlohmann::json auto_fallback;  // --to auto on a crowding disk: what was tried, and why
  if (to == "circle-domain") {
    CircleDomainOptions cd;
    static_cast<MapOptions&>(cd) = mo;
    cd.outer = a->outer;
    CircleDomainMap cm = map_to_circle_domain(mesh, input.positions, cd);
    nlohmann::json circles = nlohmann::json::array();
    for (const Circle& c : cm.circles)
      circles.push_back({{"center", {c.center.x(), c.center.y()}},
                         {"radius", c.radius},
                         {"boundary", c.boundary}});
    invariants["circles"] = circles;
    map = std::move(cm);
  } else if (to == "annulus") {
    AnnulusMapOptions am;
    static_cast<MapOptions&>(am) = mo;
    am.outer = a->outer;
    AnnulusMap an = map_to_annulus(mesh, input.positions, am);
    invariants["inner_radius"] = an.inner_radius;
    map = std::move(an);
  } else if (to == "disk") {
    DiskMapOptions dm;
    static_cast<MapOptions&>(dm) = mo;
    dm.center = a->center;
    dm.boundary_vertex = a->boundary_vertex;
    dm.method = a->disk_method == "inscribed" ? DiskMethod::inscribed_polygon
                                              : DiskMethod::punctured_annulus;
    map = map_to_disk(mesh, input.positions, dm);
  } else if (to == "free-boundary") {
    map = free_boundary(mesh, input.positions, mo, invariants, overlap_problem);
  } else if (to == "rectangle") {
    if (a->corners.empty()) throw InvalidInput("--to rectangle needs --corners a,b,c,d");
    map = map_to_rectangle(mesh, input.positions, parse_corners(a->corners), mo);
  } else if (to == "sphere") {
    SphereMapOptions sm;
    static_cast<MapOptions&>(sm) = mo;
    sm.method = a->sphere_method == "spherical" ? SphereMethod::spherical_flow
                                                : SphereMethod::punctured_plane;
    SphereMap sp = map_to_sphere_lent(mesh, input.positions, sm);
    invariants["centroid"] = {sp.centroid.x(), sp.centroid.y(), sp.centroid.z()};
    invariants["sphere_method"] = to_string(sp.method);
    if (sp.pole >= 0) invariants["pole"] = sp.pole;
    if (sp.method == SphereMethod::punctured_plane) invariants["inverted_start"] = sp.inverted_start;
    if (sp.requested_pole >= 0) invariants["requested_pole"] = sp.requested_pole;
    invariants["centering_iterations"] = sp.centering_iterations;
    invariants["layout_mismatch"] = sp.layout_mismatch;
    if (sp.status == FlowStatus::converged && a->domain) {
      domain.emplace();  // vertex i of the image is input vertex i, on the unit sphere
      domain->triangles = mesh.triangles();
      domain->positions = std::move(sp.vertex_sphere);
    }
    map = std::move(sp);
  } else if (to == "torus") {
    TorusMap tm = map_to_torus(mesh, input.positions, mo);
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
    if (tm.status == FlowStatus::converged && a->domain)
      domain = torus_domain(tm, mesh, std::max(1, a->copies));
    map = std::move(tm);
  } else if (to == "cones") {
    if (a->cones.empty()) throw InvalidInput("--to cones needs --cones FILE");
    const std::vector<Cone> cones = read_cones(a->cones);
    ConeMap cm = map_with_cones(mesh, input.positions, cones, mo);
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < cones.size(); ++i)
      list.push_back({{"vertex", cones[i].vertex},
                      {"angle", cones[i].angle},
                      {"laid_out", i < cm.laid_out.size() ? cm.laid_out[i] : 0.0}});
    invariants["cones"] = list;
    invariants["max_cone_error"] = cm.max_cone_error;
    map = std::move(cm);
  } else if (to == "hyperbolic") {
    HyperbolicMap hm = map_to_hyperbolic(mesh, input.positions, mo);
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
      invariants["polygon_base_point"] = {hm.polygon_base.x(), hm.polygon_base.y()};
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
    invariants["precision"] = hm.precision;
    if (hm.precision != "long double") {
      invariants["relation_error_rounded"] = hm.relation_error_rounded;
      nlohmann::json digits = nlohmann::json::array();
      for (const auto& d : hm.generators_digits)
        digits.push_back(nlohmann::json::array(
            {nlohmann::json::array({nlohmann::json::array({d[0], d[1]}),
                                    nlohmann::json::array({d[2], d[3]})}),
             nlohmann::json::array({nlohmann::json::array({d[4], d[5]}),
                                    nlohmann::json::array({d[6], d[7]})})}));
      invariants["fuchsian_generators_digits"] = digits;
    }
    if (hm.precision == "384 bits") {
      invariants["polygon_angle_sum"] = hm.polygon_angle_sum;
      invariants["polygon_radius"] = hm.polygon_radius;
      nlohmann::json polar = nlohmann::json::array();
      for (const auto& c : hm.polygon_polar) polar.push_back({c[0], c[1]});
      invariants["fundamental_polygon_polar"] = polar;
      invariants["canonical_refinements"] = hm.canonical_refinements;
    }
    if (!hm.canonical_failure.empty()) invariants["canonical_failure"] = hm.canonical_failure;
    if (hm.used_flips) {
      invariants["tracked_edges"] = hm.tracked_edges;
      invariants["geodesic_flipped_faces"] = hm.geodesic_flipped_faces;
      flipped_detail = fmt::format(
          "; as geodesic triangles (Klein model) {} are, the others are long thin faces that only "
          "their straight Poincare-disk drawing inverts",
          hm.geodesic_flipped_faces);
    }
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
    if (hm.status == FlowStatus::converged && a->domain)
      domain = hyperbolic_domain(hm, mesh, std::min(a->copies, 3));
    map = std::move(hm);
  } else {
    throw InvalidInput(fmt::format(
        "--to {}: unknown or not yet supported target (supported: auto, disk, rectangle, "
        "free-boundary, annulus, circle-domain, sphere, torus, hyperbolic)",
        to));
  }

  // --to auto on a disk whose Riemann map crowds beyond double precision: the free-boundary
  // flattening (free_boundary_map.hpp; it does not crowd on nearly developable surfaces like the
  // maze), with the reason in the report whether it was used or not.
  if (automatic && to == "disk" &&
      (map.crowded_boundary_vertices > 0 ||
       (map.status == FlowStatus::converged && !map.crowded_faces.empty()))) {
    const ConformalMap& disk = map;  // kept as it is unless the flattening replaces it
    const std::string reason =
        disk.crowded_boundary_vertices > 0
            ? fmt::format(
                  "the map onto the unit disk crowds {} boundary vertices below what "
                  "double precision resolves ({})",
                  disk.crowded_boundary_vertices, to_string(disk.status))
            : fmt::format("the map onto the unit disk crowds {} faces below 1e-10 of the disk",
                          disk.crowded_faces.size());
    nlohmann::json fb_invariants = nlohmann::json::object();
    std::string fb_overlap;
    ConformalMap flat = free_boundary(mesh, input.positions, mo, fb_invariants, fb_overlap);
    const bool flat_clean = flat.status == FlowStatus::converged && fb_overlap.empty() &&
                            flat.distortion.flipped_faces == 0 && flat.crowded_faces.empty() &&
                            !flat.corner_uv.empty();
    // A converged disk map that only crowds stands unless the flattening is clean.
    const bool use_flat = disk.status != FlowStatus::converged || flat_clean;
    auto_fallback = {
        {"from", "disk"}, {"to", "free_boundary"}, {"used", use_flat}, {"reason", reason}};
    if (!use_flat)
      auto_fallback["not_used_because"] =
          fb_overlap.empty()
              ? fmt::format("the flattening is not clean either ({}{})", to_string(flat.status),
                            flat.message.empty() ? "" : ": " + flat.message)
              : fb_overlap;
    if (use_flat) {
      add_costs(flat, disk);
      invariants.update(fb_invariants);
      overlap_problem = fb_overlap;
      map = std::move(flat);
    } else {
      add_costs(map, flat);
    }
  }

  const bool converged = map.status == FlowStatus::converged;
  const bool clean = converged && map.distortion.flipped_faces == 0 && map.crowded_faces.empty() &&
                     relation_problem.empty() && overlap_problem.empty() && !map.corner_uv.empty();
  std::string status = to_string(map.status), message = map.message;
  if (converged && map.distortion.flipped_faces > 0) {
    status = "flipped_faces";
    message = fmt::format(
        "{} input faces are flipped in the straight drawing after {} Delaunay flips and the "
        "repair of {} vertices",
        map.distortion.flipped_faces, map.flips,
        map.untangled_vertices + map.ear_tips.size()) + flipped_detail;
  } else if (converged && map.corner_uv.empty()) {
    status = "uv_unavailable";
  } else if (converged && !overlap_problem.empty()) {
    status = "overlap";
    message = overlap_problem;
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
  {
    nlohmann::json& j = out.report;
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
    // Where the time went ("layout": the map's work besides its flows - layout, repairs,
    // distortion, invariants); `ricci map` adds the reading and the writing of the files.
    j["phases_s"] = {{"validation", validation_s},
                     {"flow", map.seconds_flow},
                     {"layout", std::max(0.0, map.seconds - map.seconds_flow)}};
    // The flow's seconds by part (of each flow's final attempt; a discarded attempt on the
    // input triangulation counts in `flow` only).
    j["flow_phases_s"] = {{"assembly", map.flow_assembly_s},
                          {"factorization", map.flow_factorization_s},
                          {"solve", map.flow_solve_s},
                          {"line_search", map.flow_line_search_s}};
    j["flow_precision"] = map.flow_precision;
    if (!map.precision_note.empty()) j["flow_precision_note"] = map.precision_note;
    j["factorizations"] = map.factorizations;
    j["cg_iterations"] = map.krylov_iterations;
    if (converged && !map.corner_uv.empty())  // no image, nothing to measure
      j["distortion"] = {{"qc_mean", map.distortion.qc_mean},
                         {"qc_max", map.distortion.qc_max},
                         {"angle_mean", map.distortion.angle_mean},
                         {"angle_max", map.distortion.angle_max},
                         {"log_area_std", map.distortion.log_area_std},
                         {"flipped_faces", map.distortion.flipped_faces}};
    if (map.modulus) j["modulus"] = *map.modulus;
    if (converged) j.update(invariants);
    if (!auto_fallback.is_null()) j["auto_fallback"] = auto_fallback;  // whatever the outcome
  }
  out.converged = converged;
  out.clean = clean;
  out.status = status;
  out.message = message;
  out.exit_code = clean ? 0 : 1;
  out.map = std::move(map);
  out.domain = std::move(domain);
  faces_back.restore();
  return out;
}

}  // namespace

MapOutcome compute_map(const TriangleMesh& mesh, const MapArgs& args,
                       const std::function<void(const FlowProgress&)>& progress) {
  return compute_map_impl(mesh, nullptr, args, progress);
}

MapOutcome compute_map_releasing_faces(TriangleMesh& mesh, const MapArgs& args,
                                       const std::function<void(const FlowProgress&)>& progress) {
  return compute_map_impl(mesh, &mesh, args, progress);
}

}  // namespace ricci::app
