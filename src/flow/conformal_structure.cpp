#include "ricci/flow/conformal_structure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ricci/error.hpp"

namespace ricci {
namespace {

// rho(l) of the header: l^2, sinh^2(l/2), sin^2(l/2).
double rho_of_length(Geometry g, double l) {
  switch (g) {
    case Geometry::euclidean:
      return l * l;
    case Geometry::hyperbolic:
      return std::pow(std::sinh(l / 2), 2);
    case Geometry::spherical:
      return std::pow(std::sin(l / 2), 2);
  }
  return 0;
}

// P_i of the header, a factor of the denominator.
double p_factor(Geometry g, int eps, double x) {
  switch (g) {
    case Geometry::euclidean:
      return 1;
    case Geometry::hyperbolic:
      return 1 - eps * x;
    case Geometry::spherical:
      return 1 + eps * x;
  }
  return 1;
}

// u of a circle of radius gamma: log gamma, log tanh(gamma/2), log tan(gamma/2).
double u_of_radius(Geometry g, double gamma) {
  switch (g) {
    case Geometry::euclidean:
      return std::log(gamma);
    case Geometry::hyperbolic:
      return std::log(std::tanh(gamma / 2));
    case Geometry::spherical:
      return std::log(std::tan(gamma / 2));
  }
  return 0;
}

}  // namespace

const char* to_string(Scheme s) {
  switch (s) {
    case Scheme::tangential:
      return "tangential";
    case Scheme::thurston:
      return "thurston";
    case Scheme::inversive:
      return "inversive";
    case Scheme::yamabe:
      return "yamabe";
    case Scheme::virtual_radius:
      return "virtual";
    case Scheme::mixed:
      return "mixed";
  }
  return "?";
}

Scheme scheme_from_string(std::string_view name) {
  for (Scheme s : {Scheme::tangential, Scheme::thurston, Scheme::inversive, Scheme::yamabe,
                   Scheme::virtual_radius, Scheme::mixed})
    if (name == to_string(s)) return s;
  throw InvalidInput(fmt::format(
      "unknown scheme '{}': expected yamabe, tangential, thurston, inversive, virtual or mixed",
      name));
}

double eta_from_length(Geometry g, int eps_i, int eps_j, double u_i, double u_j, double l) {
  const double xi = std::exp(2 * u_i), xj = std::exp(2 * u_j);
  return (rho_of_length(g, l) * p_factor(g, eps_i, xi) * p_factor(g, eps_j, xj) - eps_i * xi -
          eps_j * xj) /
         (2 * std::exp(u_i + u_j));
}

double log_rho_slope(Geometry g, double l) {
  switch (g) {
    case Geometry::euclidean:
      return 2 / l;
    case Geometry::hyperbolic:
      return 1 / std::tanh(l / 2);
    case Geometry::spherical:
      return 1 / std::tan(l / 2);
  }
  return 2 / l;
}

bool vertex_scaling_edge_length(Geometry g, double eta, double u_i, double u_j, double& l) {
  const double Q = 2 * (eta * std::exp(u_i + u_j));
  if (!(Q > 0)) return false;
  switch (g) {
    case Geometry::euclidean:
      l = std::sqrt(Q);
      break;
    case Geometry::hyperbolic:
      l = 2 * std::asinh(std::sqrt(Q));
      break;
    case Geometry::spherical:
      if (!(Q < 1)) return false;
      l = 2 * std::asin(std::sqrt(Q));
      break;
  }
  return l > 0 && std::isfinite(l);
}

bool edge_length(Geometry g, int eps_i, int eps_j, double eta, double u_i, double u_j,
                 EdgeLength& out) {
  // x_i enters only through eps_i x_i: not computed where eps_i = 0 (vertex scaling), where
  // e^{2 u_i} alone could overflow though the length does not (vertex_scaling_edge_length).
  const double xi = eps_i != 0 ? std::exp(2 * u_i) : 0.0;
  const double xj = eps_j != 0 ? std::exp(2 * u_j) : 0.0;
  const double cross = eta * std::exp(u_i + u_j);
  const double Q = 2 * cross + eps_i * xi + eps_j * xj;
  const double Pi = p_factor(g, eps_i, xi), Pj = p_factor(g, eps_j, xj);
  if (!(Q > 0) || !(Pi > 0) || !(Pj > 0)) return false;
  const double rho = Q / (Pi * Pj);
  // d log P / d u: 0 (E2), -2 eps x / (1 - eps x) (H2), 2 eps x / (1 + eps x) (S2).
  auto dlogP = [g](int eps, double x, double P) {
    return g == Geometry::euclidean    ? 0.0
           : g == Geometry::hyperbolic ? -2 * eps * x / P
                                       : 2 * eps * x / P;
  };
  const double dlr_dui = 2 * (cross + eps_i * xi) / Q - dlogP(eps_i, xi, Pi);
  const double dlr_duj = 2 * (cross + eps_j * xj) / Q - dlogP(eps_j, xj, Pj);
  switch (g) {
    case Geometry::euclidean:
      out.l = std::sqrt(Q);
      break;
    case Geometry::hyperbolic:
      out.l = 2 * std::asinh(std::sqrt(rho));
      break;
    case Geometry::spherical:
      if (!(rho < 1)) return false;
      out.l = 2 * std::asin(std::sqrt(rho));
      break;
  }
  if (!(out.l > 0) || !std::isfinite(out.l)) return false;
  const double dlr_dl = log_rho_slope(g, out.l);
  out.dl_dui = dlr_dui / dlr_dl;
  out.dl_duj = dlr_duj / dlr_dl;
  return true;
}

StructureInit make_conformal_structure(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                       Geometry geometry, Scheme scheme,
                                       const StructureOptions& options) {
  const int nv = mesh.num_vertices(), ne = mesh.num_edges();
  if (static_cast<int>(lengths.size()) != ne)
    throw InvalidInput(
        fmt::format("make_conformal_structure: {} lengths for {} edges", lengths.size(), ne));
  std::vector<int> bad;
  for (Edge e : mesh.edges())
    if (!(lengths[e] > 0) || !std::isfinite(lengths[e])) bad.push_back(e.idx);
  if (!bad.empty())
    throw InvalidInput(fmt::format(
        "make_conformal_structure: {} edges have a non-positive or non-finite length: edges {}",
        bad.size(), format_indices(bad)));

  StructureInit init;
  ConformalStructure& cs = init.structure;
  cs.geometry = geometry;
  cs.scheme = scheme;
  cs.eps = VertexData<int>(nv, 0);
  cs.eta = EdgeData<double>(ne, 0.0);
  init.u = VertexData<double>(nv, 0.0);

  for (Vertex v : mesh.vertices()) {
    switch (scheme) {
      case Scheme::tangential:
      case Scheme::thurston:
      case Scheme::inversive:
        cs.eps[v] = 1;
        break;
      case Scheme::yamabe:
        cs.eps[v] = 0;
        break;
      case Scheme::virtual_radius:
        cs.eps[v] = -1;
        break;
      case Scheme::mixed:
        if (options.mixed_eps.empty()) {
          cs.eps[v] = mesh.is_boundary(v) ? 0 : 1;
        } else {
          if (static_cast<int>(options.mixed_eps.size()) != nv)
            throw InvalidInput(fmt::format("mixed scheme: {} eps values for {} vertices",
                                           options.mixed_eps.size(), nv));
          const int e = options.mixed_eps[v.idx];
          if (e < -1 || e > 1)
            throw InvalidInput(
                fmt::format("mixed scheme: eps of vertex {} is {}, not -1, 0 or 1", v.idx, e));
          cs.eps[v] = e;
        }
        break;
    }
  }

  // Radii: mean incircle tangent length (tangential, Thurston: gamma_i + gamma_j ~ l_ij), or a
  // fraction of the shortest incident edge (keeps every eta of the other schemes positive).
  const bool tangent_radii = scheme == Scheme::tangential || scheme == Scheme::thurston;
  std::vector<double> gamma(static_cast<std::size_t>(nv), 0.0);
  std::vector<int> count(static_cast<std::size_t>(nv), 0);
  if (tangent_radii) {
    for (Face f : mesh.faces()) {
      Halfedge h = mesh.halfedge(f);
      std::array<double, 3> l;
      std::array<int, 3> v;
      for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
        v[k] = mesh.tail(h).idx;
        l[k] = lengths[SurfaceMesh::edge(mesh.next(h))];  // opposite the tail
      }
      const double s = (l[0] + l[1] + l[2]) / 2;
      for (int k = 0; k < 3; ++k) {
        gamma[v[k]] += s - l[k];
        ++count[v[k]];
      }
    }
    for (int i = 0; i < nv; ++i)
      if (count[i]) gamma[i] /= count[i];
  } else {
    std::fill(gamma.begin(), gamma.end(), std::numeric_limits<double>::infinity());
    for (Halfedge h : mesh.halfedges())
      gamma[mesh.tail(h).idx] = std::min(gamma[mesh.tail(h).idx], lengths[SurfaceMesh::edge(h)]);
    for (double& g : gamma) g *= options.radius_fraction;
  }
  for (Vertex v : mesh.vertices())
    if (cs.eps[v] != 0 && !mesh.is_isolated(v)) init.u[v] = u_of_radius(geometry, gamma[v.idx]);

  std::vector<int> nonpositive;
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Vertex i = mesh.tail(h), j = mesh.tip(h);
    double eta = eta_from_length(geometry, cs.eps[i], cs.eps[j], init.u[i], init.u[j], lengths[e]);
    if (scheme == Scheme::tangential) eta = 1;
    if (scheme == Scheme::thurston) eta = std::clamp(eta, 0.0, 1.0);
    cs.eta[e] = eta;
    const bool needs_positive = cs.eps[i] != 1 || cs.eps[j] != 1;
    if (needs_positive ? !(eta > 0) : !(eta > -1)) nonpositive.push_back(e.idx);
    EdgeLength el;
    if (tangent_radii &&
        edge_length(geometry, cs.eps[i], cs.eps[j], eta, init.u[i], init.u[j], el)) {
      const double change = std::abs(el.l - lengths[e]) / lengths[e];
      if (change > 1e-12) ++init.changed_edges;
      init.max_relative_change = std::max(init.max_relative_change, change);
    }
  }
  if (!nonpositive.empty())
    throw InvalidInput(fmt::format(
        "make_conformal_structure: {} scheme: {} edges get eta outside its range (radius_fraction "
        "{} too large?): edges {}",
        to_string(scheme), nonpositive.size(), options.radius_fraction,
        format_indices(nonpositive)));
  return init;
}

}  // namespace ricci
