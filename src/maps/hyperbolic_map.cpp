#include "ricci/maps/hyperbolic_map.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>

#include "../layout/mpfr.hpp"
#include "binary128_generators.hpp"
#include "map_common.hpp"
#include "multiprecision_generators.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/dirichlet_domain.hpp"
#include "ricci/layout/harmonic_untangle.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/shortest_paths.hpp"
#include "ricci/topology/surface_word.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

MobiusL evaluate(const Word& w, const std::vector<MobiusL>& x) {
  MobiusL m = MobiusL::Identity();
  for (int l : w) {
    const MobiusL& g = x[static_cast<std::size_t>(std::abs(l) - 1)];
    m = m * (l > 0 ? g : inverse_det1(g));
  }
  return m;
}

double distance_to_identity(const MobiusL& m) {
  const long double plus = (m - MobiusL::Identity()).cwiseAbs().maxCoeff();
  const long double minus = (m + MobiusL::Identity()).cwiseAbs().maxCoeff();
  return static_cast<double>(std::min(plus, minus));
}

Mobius to_double(const MobiusL& m) {
  return m.cast<std::complex<double>>();
}

// Each attempt makes the input's lengths and consumes them (ricci_flow's rvalue overload), so
// that none stays beside the factorization. The first gives up after 4 steps running below 1/64.
maps_detail::FlowRun hyperbolic_flow(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                     const MapOptions& options) {
  const CurvatureTargets targets = flat_targets(mesh, false);  // Kbar = 0 at every vertex
  FlowOptions fo;
  // The holonomies integrate the metric along long paths: polish the curvature well below the
  // usual tolerance so that the group relation holds to about 1e-10.
  fo.tolerance = std::min(options.tolerance, 1e-12);
  fo.max_iterations = options.max_iterations;
  fo.progress = options.progress;
  fo.keep_factorization = true;         // the long-double polish preconditions with it
  fo.share_input_triangulation = true;  // no copy of the mesh beside the factor
  return maps_detail::flow_with_flip_fallback(
      [&](const FlowOptions& o) {
        return ricci_flow(mesh, edge_lengths(mesh, positions), Geometry::hyperbolic,
                          Scheme::yamabe, targets, o);
      },
      fo, options, false, 4, fo.stall_step_length, "H2, ");
}

}  // namespace

namespace {

HyperbolicMap closed_hyperbolic(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                const MapOptions& options, int genus) {
  const auto start = std::chrono::steady_clock::now();
  HyperbolicMap map;
  map.target = "hyperbolic";
  map.genus = genus;
  map.outer_iterations = 1;
  maps_detail::FlowRun run = hyperbolic_flow(mesh, positions, options);
  maps_detail::take_flow(map, run);
  if (map.status != FlowStatus::converged) {
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  map.hyperbolic_area = run.result.area;
  const SurfaceMesh& tri = result_triangulation(run.result, mesh);
  // The root search's two shortest-path sweeps (serial) run beside the polish (parallel itself):
  // neither reads what the other writes (1.57M faces: the sweeps 0.36 s, the polish 0.89 s).
  std::vector<int> roots;
  PolishedMetric polished;
  auto find_roots = [&] {
    // Root the loops at a central vertex: along a longest shortest path (two sweeps), at 1/2 of
    // its length, else at 13 fractions in all, keeping the root below (the matrices' sizes, and so
    // the rounding the relation amplifies, depend on where the loops are based: botijo's canonical
    // relation holds to 3.2e-7 at the best of the first 5 and to 4.0e-11 at 0.73).
    {
      // The farthest vertex reached (unreferenced vertices are never reached).
      auto farthest = [](const ShortestPaths& sp) {
        int best = -1;
        for (std::size_t v = 0; v < sp.dist.size(); ++v)
          if (std::isfinite(sp.dist[v]) &&
              (best < 0 || sp.dist[v] > sp.dist[static_cast<std::size_t>(best)]))
            best = static_cast<int>(v);
        return best;
      };
      int start_vertex = 0;
      while (tri.is_isolated(Vertex(start_vertex))) ++start_vertex;
      const ShortestPaths s1 = shortest_paths(tri, run.result.lengths, {Vertex(start_vertex)});
      const int far1 = farthest(s1);
      const ShortestPaths s2 = shortest_paths(tri, run.result.lengths, {Vertex(far1)});
      const int far2 = farthest(s2);
      const std::vector<Halfedge> diameter = path_to(tri, s2, Vertex(far2));
      for (double fraction :
           {0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.27, 0.42, 0.58, 0.73, 0.05, 0.95}) {
        int r = far1;
        for (Halfedge h : diameter)
          if (s2.dist[tri.tip(h).idx] <= s2.dist[far2] * fraction) r = tri.tip(h).idx;
        if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
      }
    }
  };
  auto polish = [&] {
    // The holonomies integrate the metric along long loops: the metric is polished in long
    // double first (max |K| from about 1e-13 to 1e-16; botijo's relation 6.6e-9 -> 4e-12).
    // A face valid in double but not in long double (a metric at the edge of the triangle
    // inequality) keeps the double lengths.
    try {
      polished = polish_hyperbolic_metric(
          tri, run.result.structure, run.result.u,
          VertexData<double>(static_cast<std::size_t>(tri.num_vertices()), 0.0), 8,
          {run.result.factorization.get(), &run.result.factorization_rows,
           std::move(run.result.hessian)});
    } catch (const InvalidInput&) {
      polished.lengths = EdgeData<long double>(run.result.lengths.size(), 0.0L);
      for (std::size_t e = 0; e < run.result.lengths.size(); ++e)
        polished.lengths.raw()[e] = run.result.lengths.raw()[e];
      polished.max_error = static_cast<long double>(run.result.max_curvature_error);
    }
  };
  tbb::parallel_invoke(find_roots, polish);
  run.result.factorization.reset();  // its memory is not needed after the polish
  map.flow_lengths = run.result.lengths.raw();  // copied here, not beside the polish's peak
  map.polished_curvature_error = static_cast<double>(polished.max_error);
  // Canonical a_i, b_i: the normal form chosen by word length, and the one chosen by the sizes
  // of the matrices and then shortened by relation-preserving moves (topology/surface_word.hpp);
  // the one whose relation holds best is kept. The matrices' sizes are what matter: a relation of
  // generators with entries E amplifies their rounding by about E^2 (fertility: the word-length
  // choice has entries 1e9, the geometric one 2e3). Up to genus 8 (the geometric choice costs
  // O(g^4) matrix products per step).
  auto relation_error_of = [&](const CanonicalBasis& c, const HomologyBasis& b,
                               const std::vector<MobiusL>& x, std::vector<MobiusL>& gens) {
    gens.clear();
    for (std::size_t i = 0; i < c.a.size(); ++i) {
      gens.push_back(evaluate(c.a[i], x));
      gens.push_back(evaluate(c.b[i], x));
    }
    auto error = [](const std::vector<MobiusL>& g) {
      MobiusL product = MobiusL::Identity();
      for (std::size_t i = 0; i + 1 < g.size(); i += 2)
        product = product * g[i] * g[i + 1] * inverse_det1(g[i]) * inverse_det1(g[i + 1]);
      const double e = distance_to_identity(product);
      return std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
    };
    // A word's matrix is as accurate as the product of its letters' sizes allows; the same
    // element developed along its geodesic is as accurate as its own size allows.
    std::vector<MobiusL> developed;
    for (const MobiusL& g : gens) {
      const std::optional<MobiusL> d =
          develop_deck_transformation(tri, polished.lengths, b.root, g);
      if (!d) break;
      developed.push_back(*d);
    }
    const double e = error(gens);
    if (developed.size() == gens.size()) {
      const double ed = error(developed);
      if (ed < e) {
        gens = std::move(developed);
        return ed;
      }
    }
    return e;
  };
  // The best canonical generators of the loops of b (holonomies x): their error.
  auto canonical_for = [&](const HomologyBasis& b, const std::vector<MobiusL>& x,
                           std::vector<MobiusL>& best) {
    const Word relation = boundary_word(tri, b);
    double best_error = relation_error_of(canonical_basis(relation), b, x, best);
    if (genus <= 8) {
      const WordSize size = [&](const Word& w) {
        return static_cast<double>(std::log(evaluate(w, x).cwiseAbs().maxCoeff()));
      };
      CanonicalBasis geometric = canonical_basis(relation, size);
      shorten(geometric, size);
      std::vector<MobiusL> gens;
      const double e = relation_error_of(geometric, b, x, gens);
      if (e < best_error) {
        best_error = e;
        best = std::move(gens);
      }
    }
    return best_error;
  };
  // The root: among those whose canonical generators satisfy the relation within 1e-8, one whose
  // canonical polygon is a fundamental polygon (simple, angle sum 2 pi) first, then the smallest
  // relation error; where none does, the one whose loop generators satisfy theirs best. The
  // errors of the candidates are mostly rounding (1e-11 to 1e-8 on fertility), so the polygon
  // must be part of the choice: by error alone, a change of rounding in the flow could pick a
  // root whose polygon winds twice (angle sum 4 pi), and lose the canonical domain.
  auto fundamental = [](const std::vector<MobiusL>& gens) {
    const FundamentalPolygon p = canonical_polygon(gens);
    return p.simple && std::abs(polygon_angle_sum(p) - 2 * std::numbers::pi_v<long double>) < 1e-6L;
  };
  auto rank = [](double error, bool polygon) {
    return std::pair<int, double>(!(error <= 1e-8) ? 2 : polygon ? 0 : 1, error);
  };
  HomologyBasis basis;
  ShortestPaths basis_tree;  // the basis's shortest-path tree, which the Dirichlet domain reuses
  std::vector<MobiusL> x, canonical_gens;
  double best_loop_error = std::numeric_limits<double>::infinity();
  double canonical_error = std::numeric_limits<double>::infinity();
  bool canonical_fundamental = false;
  // The search stops at a fundamental polygon whose relation holds to the rounding the
  // holonomies carry, which grows with the loops' lengths: 1e-12, or 1e-18 per face from 1M
  // faces on (the double torus subdivided: 3.3e-13 at 1.57M faces, 1.3e-12 at 6.3M, where
  // trying all 13 roots took 28 of the map's 86 s and gained nothing).
  const double good_enough = std::max(1e-12, 1e-18 * static_cast<double>(tri.num_faces()));
  for (int r : roots) {
    ShortestPaths tree;
    HomologyBasis b = homology_basis(tri, run.result.lengths, r, &tree);
    std::vector<MobiusL> xr, cr;
    for (const auto& loop : b.loops) xr.push_back(holonomy(tri, polished.lengths, b.root, loop));
    const double e = distance_to_identity(evaluate(boundary_word(tri, b), xr));
    const double ce = canonical_for(b, xr, cr);
    const bool cf = ce <= 1e-8 && fundamental(cr);
    const bool better = (ce <= 1e-8 || canonical_error <= 1e-8)
                            ? rank(ce, cf) < rank(canonical_error, canonical_fundamental)
                            : (e < best_loop_error || !std::isfinite(best_loop_error));
    if (!better && basis.root.valid()) continue;
    best_loop_error = e;
    canonical_error = ce;
    canonical_fundamental = cf;
    basis = std::move(b);
    basis_tree = std::move(tree);
    x = std::move(xr);
    canonical_gens = std::move(cr);
    if (canonical_error <= good_enough && canonical_fundamental) break;
  }
  const Word relation = boundary_word(tri, basis);
  for (const MobiusL& g : x) map.loop_generators.push_back(to_double(g));
  FundamentalPolygon polygon;
  map.canonical_relation_error = canonical_error;
  const double loop_error = distance_to_identity(evaluate(relation, x));
  // The canonical words can be long, and their matrices then too large for the relation to be
  // checked in double precision; the loop generators with their own relation are kept instead.
  if (std::isfinite(canonical_error) && canonical_error <= std::max(1e-8, 10 * loop_error)) {
    map.canonical = true;
    for (const MobiusL& g : canonical_gens) map.generators.push_back(to_double(g));
    map.relation_error = canonical_error;
    // The canonical polygon: the images of the base point (the root, at 0 in this frame) under
    // the prefixes of a_1 b_1 a_1^-1 b_1^-1 ..., joined by geodesics. Its interior angles, from
    // the geodesic directions at each corner, sum to 2 pi when it is a fundamental polygon (one
    // vertex cycle), and then its area (4g - 2) pi - 2 pi is 4 pi (g - 1).
    polygon = canonical_polygon(canonical_gens);
    const long double angle_sum = polygon_angle_sum(polygon);
    for (const auto& c : polygon.corners)
      map.polygon.push_back(Vec2(static_cast<double>(c.real()), static_cast<double>(c.imag())));
    map.polygon_partner = polygon.partner;
    for (const MobiusL& t : polygon.pairing) map.polygon_pairings.push_back(to_double(t));
    map.polygon_angle_sum = static_cast<double>(angle_sum);
  } else {
    map.canonical = false;
    for (const MobiusL& g : x) map.generators.push_back(to_double(g));
    map.relation = relation;
    map.relation_error =
        std::isfinite(loop_error) ? loop_error : std::numeric_limits<double>::max();
    // Beyond long double (binary128_generators.hpp).
    if (!(map.relation_error <= 1e-10)) {
      const auto quad = maps_detail::binary128_loop_generators(tri, run.result, basis, relation);
      if (quad && quad->relation_error < map.relation_error) {
        map.relation_error = quad->relation_error;
        map.relation_error_rounded = quad->relation_error_rounded;
        map.precision = "binary128";
        map.polished_curvature_error = quad->curvature_error;
        map.generators = quad->generators;
        map.generators_digits = quad->digits;
      }
    }
    // Canonical generators from a canonical system of loops built on the surface, in 384 bits
    // (multiprecision_generators.hpp): no cut-and-paste of the tree-cotree relation, only the
    // conjugations of handles nested where spokes run through other handles.
    const maps_detail::GeneratorsMP cmp =
        maps_detail::canonical_generators_mp(tri, run.result, basis.root);
    map.canonical_refinements = cmp.refinements;
    if (!cmp.failure.empty()) {
      map.canonical_failure = cmp.failure;
    } else if (!(cmp.relation_error <= 1e-8)) {
      map.canonical_failure = fmt::format(
          "the canonical system's relation holds only to {:.3g} in 384 bits", cmp.relation_error);
    } else {
      map.canonical = true;
      map.precision = mp::kPrecisionName;
      map.rounded_generators = true;
      map.generators = cmp.generators;
      map.generators_digits = cmp.digits;
      map.relation.clear();
      map.relation_error = map.canonical_relation_error = cmp.relation_error;
      map.relation_error_rounded = cmp.relation_error_rounded;
      map.polished_curvature_error = cmp.curvature_error;
      map.polygon_angle_sum = cmp.polygon_angle_sum;
      map.polygon_radius = cmp.polygon_radius;
      map.polygon_polar = cmp.polygon_polar;
    }
  }

  // Systole over reduced words of length <= 3 in the generators and their inverses, and (the
  // group is the same) in the loop generators: a short geodesic that needs a long word in one
  // basis may need a short one in the other.
  std::vector<Mobius> letters;
  for (const Mobius& g : map.generators) {
    letters.push_back(g);
    letters.push_back(inverse_det1(g));
  }
  map.systole = std::numeric_limits<double>::infinity();
  auto consider = [&](const Mobius& m) {
    const double tr = std::abs(m.trace().real());
    if (tr > 2) map.systole = std::min(map.systole, 2 * std::acosh(tr / 2));
  };
  auto words_up_to_3 = [&](const std::vector<Mobius>& l) {
    const std::size_t n = l.size();
    for (std::size_t i = 0; i < n; ++i) {
      consider(l[i]);
      for (std::size_t j = 0; j < n; ++j) {
        if (j == (i ^ 1)) continue;  // g g^-1
        const Mobius ij = l[i] * l[j];
        consider(ij);
        for (std::size_t k = 0; k < n; ++k)
          if (k != (j ^ 1)) consider(ij * l[k]);
      }
    }
  };
  // Generators known only in 384 bits have entries up to e^37 in double: their products' traces
  // are rounding, and the loop generators stand in for them.
  if (!map.rounded_generators) words_up_to_3(letters);
  if (map.canonical) {
    std::vector<Mobius> loop_letters;
    for (const MobiusL& g : x) {
      loop_letters.push_back(to_double(g));
      loop_letters.push_back(to_double(inverse_det1(g)));
    }
    words_up_to_3(loop_letters);
  }

  // The fundamental domain: a discrete Dirichlet domain about the root
  // (layout/dirichlet_domain.hpp), laid out in the frame of the holonomies (the root at 0, its
  // halfedge along the real axis), so that the generators act on its coordinates; the input faces
  // are placed in it when the flow flipped edges.
  std::optional<DirichletDomain> domain;
  try {
    domain = dirichlet_domain(tri, run.result.lengths, basis.root, &basis_tree);
  } catch (const InvalidInput& e) {
    // The metric and the group are fine; only the picture cannot be drawn.
    map.message = e.what();
    map.corner_uv.clear();
    map.vertex_uv.clear();
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  const DirichletDomain& dirichlet = *domain;
  for (Edge e : tri.edges()) map.domain_sides += 2 * dirichlet.cut[e];
  map.domain = "dirichlet";
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  if (!map.used_flips) {
    map.corner_uv.assign(3 * nf, Vec2::Zero());
    for (std::size_t c = 0; c < 3 * nf; ++c)
      map.corner_uv[c] = dirichlet.layout.corner[Corner(static_cast<int>(c))];
  } else {
    // The input edges followed through the flips give each input face's exact lift; nearest
    // lifts are the fallback when the replay does not reproduce the flow's triangulation.
    SurfaceMesh replayed;
    const auto paths = track_edges(mesh, run.result.flip_log, &replayed);
    bool same = paths.has_value() && replayed.num_faces() == tri.num_faces();
    for (Face f : tri.faces())
      if (same && replayed.face_vertices(f) != tri.face_vertices(f)) same = false;
    DomainPlacement placed;
    if (same) {
      placed = place_tracked(dirichlet, tri, run.result.lengths, mesh, *paths);
      same = placed.open_faces == 0;
    }
    if (!same) placed = place_in_domain(dirichlet, tri, mesh);
    // Unfolded by the harmonic map, then repaired as straight triangles; untangled_vertices
    // counts the vertices that all of it moved by more than 1e-6 (hyperbolic distance).
    const std::vector<std::complex<double>> conformal = placed.offset;
    if (harmonic_untangle(mesh, placed).inconsistent_edges == 0) {
      untangle_straight(mesh, placed);
      unfold_straight(mesh, placed);
    }
    map.untangled_vertices = 0;
    for (std::size_t v = 0; v < conformal.size(); ++v)
      map.untangled_vertices += hyperbolic_distance(conformal[v], placed.offset[v]) > 1e-6;
    map.tracked_edges = same;
    map.corner_uv = std::move(placed.corner_uv);
  }
  // Into the canonical polygon, centred: the isometry M taking a centre of the polygon's corners
  // (layout/fundamental_polygon.hpp's centred) to 0 moves the polygon and the domain and conjugates
  // the group (g -> M g M^-1, leaving traces, relation and systole unchanged); then each face is
  // moved by the group element that carries its centroid (the mean of its corners in the Klein
  // model, where the face is a straight triangle) into the polygon.
  if (map.canonical && polygon.simple) {
    using CL = std::complex<long double>;
    auto to_klein = [](CL z) { return 2.0L * z / (1.0L + std::norm(z)); };
    MobiusL M = MobiusL::Identity();
    FundamentalPolygon centred = ricci::centred(polygon, &M);
    if (!centred.simple) {  // no inside point found after the move: keep the polygon where it is
      centred = polygon;
      M = MobiusL::Identity();
    }
    const MobiusL Mi = inverse_det1(M);
    const std::vector<CL> klein = klein_corners(centred);  // for the test of each face, once
    std::vector<Vec2> moved(map.corner_uv.size());
    auto centroid_of = [&](const CL (&z)[3]) {
      return (to_klein(z[0]) + to_klein(z[1]) + to_klein(z[2])) / 3.0L;
    };
    // Faces in parallel, in fixed blocks of at most 1024 (simple_partitioner: the same split for
    // any thread count, so the same bits). Each block tries the last move it located first:
    // neighbours in index order mostly share it, three faces in four lie outside the polygon
    // after the centring, and the walk through the tiling is what costs.
    std::atomic<bool> failed{false};
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nf, 1024),
        [&](const tbb::blocked_range<std::size_t>& range) {
          std::optional<MobiusL> last;  // the last move a face of the block was located by
          for (std::size_t f = range.begin();
               f != range.end() && !failed.load(std::memory_order_relaxed); ++f) {
            CL z[3];
            for (std::size_t k = 0; k < 3; ++k) {
              const Vec2& p = map.corner_uv[3 * f + k];
              z[k] = act(M, CL(p.x(), p.y()));
            }
            bool placed = contains_klein(klein, centroid_of(z));  // inside already
            if (!placed && last) {
              CL w[3];
              for (std::size_t k = 0; k < 3; ++k) w[k] = act(*last, z[k]);
              if (contains_klein(klein, centroid_of(w))) {
                for (std::size_t k = 0; k < 3; ++k) z[k] = w[k];
                placed = true;
              }
            }
            // The Klein centroid is not carried along by isometries: locate it again after the move
            // until the moved face's own centroid is inside. A face whose centroid lies on a side
            // may go back and forth across it; it stays where the third move puts it (straddling).
            MobiusL move = MobiusL::Identity();
            bool located = false;
            for (int round = 0; !placed && round < 3; ++round) {
              const CL centroid = centroid_of(z);
              if (contains_klein(klein, centroid)) break;
              const std::optional<MobiusL> g = locate(
                  centred, klein, centroid / (1.0L + std::sqrt(1.0L - std::norm(centroid))), 5000);
              if (!g) {
                failed.store(true, std::memory_order_relaxed);
                break;
              }
              if ((*g - MobiusL::Identity()).cwiseAbs().maxCoeff() < 1e-12L) break;
              for (CL& w : z) w = act(*g, w);
              move = *g * move;
              located = true;
            }
            if (located) last = move;
            for (std::size_t k = 0; k < 3; ++k)
              moved[3 * f + k] =
                  Vec2(static_cast<double>(z[k].real()), static_cast<double>(z[k].imag()));
          }
        },
        tbb::simple_partitioner());
    const bool all = !failed.load();
    // A long, thin polygon reaches where the disk model cannot draw faces in double precision
    // (botijo: corners at 1 - |z| = 2e-9, 50 faces inverted): the cut-graph domain is kept
    // unless the polygon's has no more inverted faces.
    auto inverted = [&](const std::vector<Vec2>& uv) {
      int count = 0;
      for (std::size_t f = 0; f < nf; ++f) {
        const Vec2 e1 = uv[3 * f + 1] - uv[3 * f], e2 = uv[3 * f + 2] - uv[3 * f];
        count += !(e1.x() * e2.y() - e1.y() * e2.x() > 0);
      }
      return count;
    };
    if (all && inverted(moved) <= inverted(map.corner_uv)) {
      map.corner_uv = std::move(moved);
      map.domain = "canonical_polygon";
      for (std::size_t k = 0; k < centred.corners.size(); ++k)
        map.polygon[k] = Vec2(static_cast<double>(centred.corners[k].real()),
                              static_cast<double>(centred.corners[k].imag()));
      map.polygon_base = map.polygon[0];  // corner 0 is the root's image
      for (std::size_t i = 0; i < map.generators.size(); ++i)
        map.generators[i] = to_double(M * canonical_gens[i] * Mi);
      for (std::size_t k = 0; k < map.polygon_pairings.size(); ++k)
        map.polygon_pairings[k] = to_double(centred.pairing[k]);
    }
  }
  map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
  for (Face f : mesh.faces())
    for (int k = 0; k < 3; ++k)
      map.vertex_uv[mesh.face_vertices(f)[static_cast<std::size_t>(k)].idx] =
          map.corner_uv[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k)];
  map.distortion = maps_detail::input_distortion(mesh, positions, map.corner_uv);
  for (std::size_t f = 0; f < nf; ++f) {
    Complex k[3];
    for (std::size_t c = 0; c < 3; ++c) {
      const Complex z(map.corner_uv[3 * f + c].x(), map.corner_uv[3 * f + c].y());
      k[c] = 2.0 * z / (1.0 + std::norm(z));
    }
    map.geodesic_flipped_faces += !(((k[1] - k[0]) * std::conj(k[2] - k[0])).imag() < 0);
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace

HyperbolicMap map_to_hyperbolic(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  int components = 0;
  mesh.vertex_components(&components);
  const auto topo = mesh.component_topology();
  const int chi = components == 1 ? topo[0].euler : 0;
  if (components != 1 || chi >= 0)
    throw TopologyError(fmt::format(
        "map_to_hyperbolic: needs one surface of negative Euler characteristic (closed of genus "
        ">= 2, or with boundary and chi < 0), got {} component(s){}",
        components,
        components == 0 ? std::string()
                        : fmt::format(", the first of genus {} with {} boundary loops",
                                      topo[0].genus, topo[0].boundaries)));
  if (topo[0].boundaries == 0) return closed_hyperbolic(mesh, positions, options, topo[0].genus);

  // With boundary: the double (a mirrored copy glued along the boundary) is closed, of genus
  // 2g + b - 1; its uniformization is symmetric under the reflection, which fixes the glued
  // loops pointwise, so they are geodesics and each half is the surface with geodesic boundary.
  // Interior edges joining two boundary vertices would appear twice in the double: they are
  // split at their midpoints first (the surface, a union of flat triangles, is unchanged).
  std::vector<Vec3> split_positions(positions.begin(), positions.begin() + mesh.num_vertices());
  std::vector<Triangle> split_faces;
  std::vector<int> origin;  // input face of each split face
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    split_faces.push_back({vs[0].idx, vs[1].idx, vs[2].idx});
    origin.push_back(f.idx);
  }
  for (int round = 0;; ++round) {
    const SurfaceMesh cur(static_cast<int>(split_positions.size()), split_faces);
    Edge chord;
    for (Edge e : cur.edges()) {
      const Halfedge h = SurfaceMesh::halfedge(e);
      if (!cur.is_boundary(e) && cur.is_boundary(cur.tail(h)) && cur.is_boundary(cur.tip(h))) {
        chord = e;
        break;
      }
    }
    if (!chord.valid() || round > mesh.num_edges()) break;
    const Halfedge h = SurfaceMesh::halfedge(chord);
    const int a = cur.tail(h).idx, b = cur.tip(h).idx;
    const int m = static_cast<int>(split_positions.size());
    split_positions.push_back((split_positions[static_cast<std::size_t>(a)] +
                               split_positions[static_cast<std::size_t>(b)]) /
                              2);
    for (const Face f : {cur.face(h), cur.face(SurfaceMesh::twin(h))}) {
      Triangle& t = split_faces[static_cast<std::size_t>(f.idx)];
      // Rotate t so that it reads (x, y, c) with {x, y} = {a, b}.
      while (!((t[0] == a && t[1] == b) || (t[0] == b && t[1] == a))) t = {t[1], t[2], t[0]};
      const Triangle second = {m, t[1], t[2]};
      t = {t[0], m, t[2]};
      split_faces.push_back(second);
      origin.push_back(origin[static_cast<std::size_t>(f.idx)]);
    }
  }
  const SurfaceMesh split(static_cast<int>(split_positions.size()), split_faces);
  const int nv = split.num_vertices();
  std::vector<int> twin_vertex(static_cast<std::size_t>(nv), -1);
  std::vector<Vec3> doubled = split_positions;
  for (Vertex v : split.vertices())
    if (!split.is_boundary(v) && !split.is_isolated(v)) {
      twin_vertex[v.idx] = static_cast<int>(doubled.size());
      doubled.push_back(split_positions[static_cast<std::size_t>(v.idx)]);
    } else {
      twin_vertex[v.idx] = v.idx;
    }
  std::vector<Triangle> faces;
  for (Face f : split.faces()) {
    const auto vs = split.face_vertices(f);
    faces.push_back({vs[0].idx, vs[1].idx, vs[2].idx});
  }
  for (Face f : split.faces()) {
    const auto vs = split.face_vertices(f);
    faces.push_back({twin_vertex[vs[0].idx], twin_vertex[vs[2].idx], twin_vertex[vs[1].idx]});
  }
  const SurfaceMesh dmesh(static_cast<int>(doubled.size()), faces);
  const int dgenus = 2 * topo[0].genus + topo[0].boundaries - 1;
  HyperbolicMap map = closed_hyperbolic(dmesh, doubled, options, dgenus);
  map.doubled = true;
  map.genus = topo[0].genus;
  map.hyperbolic_area /= 2;
  // Geodesic boundary lengths: translation lengths of the boundary loops' holonomies in the
  // double (on its own triangulation: only when the flow needed no flips).
  if (map.status == FlowStatus::converged && !map.used_flips && !map.flow_lengths.empty()) {
    EdgeData<double> dl(map.flow_lengths.size(), 0.0);
    dl.raw() = map.flow_lengths;
    for (const BoundaryLoop& loop : mesh.boundary_loops()) {
      // The loop's halfedges in the double, with the original faces on their left.
      std::vector<Halfedge> path;
      bool twinned = false;
      for (Halfedge h : loop.halfedges) {
        // The interior halfedge of the original side.
        const Halfedge t = mesh.is_boundary(h) ? SurfaceMesh::twin(h) : h;
        twinned = t != h;
        const Vertex a = mesh.tail(t), b = mesh.tip(t);
        Halfedge found;
        dmesh.for_each_outgoing(a, [&](Halfedge x) {
          if (dmesh.tip(x) == b && !found.valid() && dmesh.face(x).idx < split.num_faces())
            found = x;
        });
        path.push_back(found);
      }
      if (twinned) std::reverse(path.begin(), path.end());  // t runs against the loop
      if (std::any_of(path.begin(), path.end(), [](Halfedge x) { return !x.valid(); })) continue;
      const MobiusL m = holonomy(dmesh, dl, dmesh.tail(path.front()), path);
      const double tr = static_cast<double>(std::abs(m.trace().real()));
      map.boundary_lengths.push_back(tr > 2 ? 2 * std::acosh(tr / 2) : 0.0);
    }
  }
  // The original half: its faces and vertices come first in the double. An input face split
  // along chords is the union of its split faces, which the cut of the domain may have laid out
  // in different copies: each is brought next to the first by the isometry matching their shared
  // edge, and the input corners are read from the pieces so assembled.
  if (map.status == FlowStatus::converged && !map.corner_uv.empty()) {
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    std::vector<std::vector<std::size_t>> pieces(nf);
    for (std::size_t sf = 0; sf < split_faces.size(); ++sf)
      pieces[static_cast<std::size_t>(origin[sf])].push_back(sf);
    auto at = [&](std::size_t sf, int j) {
      const Vec2& p = map.corner_uv[3 * sf + static_cast<std::size_t>(j)];
      return Complex(p.x(), p.y());
    };
    std::vector<Vec2> corners(3 * nf, Vec2::Zero());
    for (Face f : mesh.faces()) {
      const std::vector<std::size_t>& list = pieces[static_cast<std::size_t>(f.idx)];
      // Placed corners: vertex -> position, grown piece by piece across shared edges.
      std::vector<std::pair<int, Complex>> placed;
      auto find = [&](int v) -> const Complex* {
        for (const auto& [w, z] : placed)
          if (w == v) return &z;
        return nullptr;
      };
      std::vector<char> done(list.size(), 0);
      for (int j = 0; j < 3; ++j)
        placed.emplace_back(split_faces[list[0]][static_cast<std::size_t>(j)], at(list[0], j));
      done[0] = 1;
      for (bool progress = true; progress;) {
        progress = false;
        for (std::size_t i = 1; i < list.size(); ++i) {
          if (done[i]) continue;
          const Triangle& t = split_faces[list[i]];
          int shared[2], slot[2], n = 0;
          for (int j = 0; j < 3 && n < 2; ++j)
            if (find(t[static_cast<std::size_t>(j)])) {
              shared[n] = t[static_cast<std::size_t>(j)];
              slot[n++] = j;
            }
          if (n < 2) continue;
          const Mobius A = frame(*find(shared[0]), *find(shared[1])) *
                           inverse_det1(frame(at(list[i], slot[0]), at(list[i], slot[1])));
          for (int j = 0; j < 3; ++j)
            if (!find(t[static_cast<std::size_t>(j)]))
              placed.emplace_back(t[static_cast<std::size_t>(j)], act(A, at(list[i], j)));
          done[i] = 1;
          progress = true;
        }
      }
      const auto vs = mesh.face_vertices(f);
      for (int k = 0; k < 3; ++k) {
        const Complex z = *find(vs[static_cast<std::size_t>(k)].idx);
        corners[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k)] =
            Vec2(z.real(), z.imag());
      }
    }
    map.corner_uv = std::move(corners);
  } else {
    map.corner_uv.clear();
  }
  map.vertex_uv.resize(static_cast<std::size_t>(mesh.num_vertices()));
  if (!map.corner_uv.empty() && map.status == FlowStatus::converged)
    map.distortion = maps_detail::input_distortion(mesh, positions, map.corner_uv);
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
