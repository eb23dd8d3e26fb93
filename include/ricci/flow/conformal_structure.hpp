// The unified discrete conformal structures of the discrete surface Ricci flow (Zhang, Guo, Zeng,
// Luo, Yau, Gu, "The unified discrete surface Ricci flow", Graphical Models 2014; DESIGN.md
// section 3): a scheme coefficient eps_i in {+1, 0, -1} per vertex, a conformal structure
// coefficient eta_ij per edge, and a conformal factor u_i per vertex determine every edge length:
//
//   E2  l^2        = 2 eta e^(u_i+u_j) + eps_i e^(2u_i) + eps_j e^(2u_j)
//   H2  cosh l     = (4 eta e^(u_i+u_j) + (1 + eps_i x_i)(1 + eps_j x_j)) / ((1 - eps_i x_i)(1 -
//   eps_j x_j)) S2  cos l      = (-4 eta e^(u_i+u_j) + (1 - eps_i x_i)(1 - eps_j x_j)) / ((1 +
//   eps_i x_i)(1 + eps_j x_j))
//
// with x_i = e^(2 u_i). Subtracting the denominators gives forms without cancellation, used here:
// with Q = 2 eta e^(u_i+u_j) + eps_i x_i + eps_j x_j (the E2 l^2) and P_i = 1, 1 - eps_i x_i,
// 1 + eps_i x_i in E2, H2, S2,
//   rho(l) = Q / (P_i P_j),  rho = l^2 (E2), sinh^2(l/2) (H2), sin^2(l/2) (S2).
// Hence d log rho / d u_i = 2 (eta e^(u_i+u_j) + eps_i x_i) / Q - d log P_i / d u_i, and
// d l / d u_i = (d log rho / d u_i) / (d log rho / d l), d log rho / d l = 2/l, coth(l/2),
// cot(l/2).
//
// | scheme      | eps | eta                  | radius gamma (eps = +1)                         |
// | tangential  | +1  | 1                    | E2 e^u, H2 tanh(gamma/2) = e^u, S2 tan(gamma/2) =
// e^u | | thurston    | +1  | cos(angle) in [0, 1] | | | inversive   | +1  | > 0                  |
// | | yamabe      |  0  | > 0                  | (vertex scaling: l = e^((u_i+u_j)/2) l_0 in E2) |
// | virtual     | -1  | > 0                  |                                                 |
// | mixed       | per vertex                 |                                                 |
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "ricci/geometry/triangle.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

enum class Scheme { tangential, thurston, inversive, yamabe, virtual_radius, mixed };
const char* to_string(Scheme s);
Scheme scheme_from_string(std::string_view name);  // "virtual" names virtual_radius; throws

struct ConformalStructure {
  Geometry geometry = Geometry::euclidean;
  Scheme scheme = Scheme::yamabe;
  VertexData<int> eps;   // scheme coefficient per vertex
  EdgeData<double> eta;  // conformal structure coefficient per edge
};

struct StructureOptions {
  // Radii for eps = +1 and -1 vertices in the inversive, virtual and mixed schemes: this fraction
  // of the shortest incident edge. Tangential and Thurston take the mean incircle tangent length.
  double radius_fraction = 1.0 / 3.0;
  // Scheme::mixed: eps per vertex (size V). Empty: +1 at interior vertices, 0 on the boundary.
  std::vector<int> mixed_eps;
};

struct StructureInit {
  ConformalStructure structure;
  VertexData<double> u;  // the conformal factors at which edge_length() gives the input lengths
  // Tangential and Thurston cannot reproduce general lengths: the number of edges whose length
  // changed (eta forced to 1, or clamped into [0, 1]) and the largest relative change.
  int changed_edges = 0;
  double max_relative_change = 0;
};

// Builds the structure on `mesh` whose lengths at the returned u equal `lengths` (up to the
// documented changes for tangential and Thurston). Lengths are in the background geometry (for
// S2 every face's perimeter must be below 2 pi). Throws InvalidInput for a wrong mixed_eps size
// or values, non-positive lengths, or an edge whose eta would not be positive where the scheme
// needs it.
StructureInit make_conformal_structure(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                       Geometry geometry, Scheme scheme,
                                       const StructureOptions& options = {});

struct EdgeLength {
  double l = 0, dl_dui = 0, dl_duj = 0;
};

// The eta for which edge_length() gives length l: (rho(l) P_i P_j - eps_i x_i - eps_j x_j) /
// (2 e^(u_i + u_j)), the inverse of the length formulas. Used to set up structures and after
// flips.
double eta_from_length(Geometry g, int eps_i, int eps_j, double u_i, double u_j, double l);

// d log rho / d l at length l: 2 / l (E2), coth(l/2) (H2), cot(l/2) (S2).
double log_rho_slope(Geometry g, double l);
// d l / d u_i = d l / d u_j of a vertex-scaling edge (eps_i = eps_j = 0, where
// d log rho / d u_i = 1): 1 / log_rho_slope(g, l), bit for bit what edge_length() returns.
inline double vertex_scaling_length_derivative(Geometry g, double l) {
  return 1 / log_rho_slope(g, l);
}

// The length alone where eps_i = eps_j = 0 (vertex scaling): Q = 2 eta e^{u_i + u_j} and
// l = sqrt(Q), 2 asinh(sqrt(Q)), 2 asin(sqrt(Q)): bit for bit edge_length()'s l, with one
// exponential instead of three and no derivative (the flows' metric evaluation takes it for
// every edge of every trial). False exactly where edge_length() is (Q <= 0, in S2 Q >= 1, or l
// not finite).
bool vertex_scaling_edge_length(Geometry g, double eta, double u_i, double u_j, double& l);

// Length of an edge with endpoint data (eps_i, u_i), (eps_j, u_j) and coefficient eta, with its
// partial derivatives. Returns false when no real length exists (Q <= 0, P_i <= 0, or in S2
// rho >= 1).
bool edge_length(Geometry g, int eps_i, int eps_j, double eta, double u_i, double u_j,
                 EdgeLength& out);

}  // namespace ricci
