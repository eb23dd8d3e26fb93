// Normal form of surface relations (topology/surface_word.hpp): the canonical commutators are a
// conjugate of the input relation, checked symbolically (free group) and through random matrix
// representations (conjugate words have equal traces).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "ricci/error.hpp"
#include "ricci/topology/surface_word.hpp"

namespace ricci {
namespace {

Word commutator_product(const CanonicalBasis& b) {
  Word w;
  for (std::size_t i = 0; i < b.a.size(); ++i)
    w = concat({w, b.a[i], b.b[i], inverse(b.a[i]), inverse(b.b[i])});
  return free_reduce(w);
}

Word cyclic_reduce(Word w) {
  w = free_reduce(w);
  while (w.size() >= 2 && w.front() == -w.back()) w = Word(w.begin() + 1, w.end() - 1);
  return w;
}

bool is_rotation(const Word& a, const Word& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t r = 0; r < a.size(); ++r) {
    bool same = true;
    for (std::size_t i = 0; i < a.size() && same; ++i) same = a[(i + r) % a.size()] == b[i];
    if (same) return true;
  }
  return a.empty();
}

Eigen::Matrix2d evaluate(const Word& w, const std::vector<Eigen::Matrix2d>& gens) {
  Eigen::Matrix2d m = Eigen::Matrix2d::Identity();
  for (int x : w) {
    const Eigen::Matrix2d& g = gens[static_cast<std::size_t>(std::abs(x) - 1)];
    m = m * (x > 0 ? g : Eigen::Matrix2d(g.inverse()));
  }
  return m;
}

void expect_canonical_conjugate(const Word& relation) {
  const CanonicalBasis b = canonical_basis(relation);
  ASSERT_EQ(b.a.size() * 4, relation.size());
  EXPECT_TRUE(is_rotation(cyclic_reduce(commutator_product(b)), cyclic_reduce(relation)));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Matrix2d> gens;
  for (std::size_t i = 0; i < relation.size() / 2; ++i) {
    Eigen::Matrix2d g;
    g << 1 + 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 1 + 0.3 * u(rng);
    gens.push_back(g / std::sqrt(g.determinant()));
  }
  EXPECT_NEAR(evaluate(commutator_product(b), gens).trace(), evaluate(relation, gens).trace(),
              1e-9);
}

TEST(SurfaceWord, CanonicalRelationStaysCanonical) {
  expect_canonical_conjugate({1, 2, -1, -2, 3, 4, -3, -4});
}

TEST(SurfaceWord, OctagonWithOppositeSidesGlued) {
  expect_canonical_conjugate({1, 2, 3, 4, -1, -2, -3, -4});
}

TEST(SurfaceWord, TorusWords) {
  expect_canonical_conjugate({1, 2, -1, -2});
  expect_canonical_conjugate({2, 1, -2, -1});
  expect_canonical_conjugate({1, -2, -1, 2});
}

TEST(SurfaceWord, ScrambledGenusThreeRelation) {
  // Rotations and relabellings of a genus-3 polygon with a non-standard gluing.
  expect_canonical_conjugate({1, 2, 3, -1, 4, -3, 5, -2, 6, -4, -5, -6});
  expect_canonical_conjugate({3, 1, -2, 5, -3, 4, 2, -5, 6, -1, -4, -6});
}

TEST(SurfaceWord, RefusesWordsThatAreNoSurfaceRelation) {
  EXPECT_THROW(canonical_basis({1, 2, 1, -2}), InvalidInput);
  EXPECT_THROW(canonical_basis({1, -1, 0}), InvalidInput);
}

}  // namespace
}  // namespace ricci
