// Fill-reducing elimination order by nested dissection on breadth-first level structures (A.
// George, "Nested dissection of a regular finite element mesh", SIAM J. Numer. Anal. 10, 1973;
// the level-structure separators of George and Liu, "Computer solution of large sparse positive
// definite systems", 1981, ch. 8). For the Hessian of a Ricci flow, whose graph is the mesh's
// vertex graph, a separator is a ring of vertices, and on a regular mesh (a subdivision, a
// remeshing) nested dissection gives nnz(L) = O(n log n) and O(n^1.5) flops (Lipton, Rose and
// Tarjan 1979), fewer than minimum degree: on a 1M-face subdivided hemisphere (511k unknowns)
// this order's Cholesky factor has 2.8e7 nonzeros and needs 9.6e9 flops, AMD's 4.3e7 and 3.2e10,
// METIS's 2.7e7 and 9.3e9 (CHOLMOD's counts); the order takes 0.3 s where AMD takes 0.7 to 1.0 s
// and METIS 2.7 s. Level structures are a crude partitioner, though: on irregular meshes (scans,
// CAD meshes of needle triangles, even subdivided) the factor has 1.1 to 1.7 times AMD's nonzeros
// (horse 1.29, stanford-bunny 1.22, turbineblade subdivided twice 1.66), and SparseCholesky keeps
// AMD there (sparse_cholesky.hpp).
//
// The order. Vertices of degree above max(64, 10 sqrt n) ("dense", as AMD treats them) go last.
// Each connected component is dissected on its own. A component of more than `leaf_size`
// vertices is dissected thus:
//   1. a pseudo-peripheral root r: breadth-first search from any vertex, then again from a vertex
//      of least degree in the last level (`peripheral_passes` times, while the depth grows);
//   2. the levels L_0 = {r}, L_1, ..., L_d of the search from r; each level L_k separates the
//      levels below it from those above it;
//   3. the separator: the smallest level L_k with at least `min_balance` of the vertices below
//      it and above it, thinned to the vertices of L_k with a neighbour in L_(k+1) (the others
//      join the part below); when no level is that balanced, the median level, whole;
//   4. the order: the part below, dissected, then the part above, dissected, then the separator.
// A component whose separating level would be its first or last (a clique, a star: diameter
// below 3, mostly) keeps the input order. Parts above 2^14 vertices are dissected in parallel
// (TBB); the order does not depend on the number of threads.
//
// The result is a permutation p of 0..n-1: p[k] is the k-th vertex eliminated, the order CHOLMOD
// takes as a "given" ordering (cholmod_analyze_p).
#pragma once

#include <Eigen/SparseCore>
#include <vector>

namespace ricci {

struct NestedDissectionOptions {
  int leaf_size = 16;         // components of at most this many vertices keep their order
  double min_balance = 0.3;   // least share of the vertices on each side of a separator, in
                              // [0.1, 0.5): smaller shares could cut a path 2 vertices at a time
  int peripheral_passes = 1;  // extra searches for a pseudo-peripheral root
};

// The order for the graph of the pattern of the square matrix A: vertices i != j are adjacent
// when A(i,j) or A(j,i) is stored (values and the diagonal are ignored; only one triangle needs
// to be stored). Throws InvalidInput if A is not square, has more than 2^29 rows or 2^30 stored
// entries, or options are out of range.
template <class StorageIndex>
std::vector<int> nested_dissection_order(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, StorageIndex>& A,
    const NestedDissectionOptions& options = {});

// The same for a graph in compressed form: the neighbours of v are adjncy[xadj[v] .. xadj[v+1]),
// each edge listed at both ends, no self-loops (throws InvalidInput otherwise, naming the vertex).
std::vector<int> nested_dissection_order(const std::vector<int>& xadj,
                                         const std::vector<int>& adjncy,
                                         const NestedDissectionOptions& options = {});

}  // namespace ricci
