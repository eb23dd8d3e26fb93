#include "ricci/topology/surface_word.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <map>

#include "ricci/error.hpp"

namespace ricci {

Word inverse(const Word& w) {
  Word r(w.rbegin(), w.rend());
  for (int& x : r) x = -x;
  return r;
}

Word concat(std::initializer_list<Word> parts) {
  Word r;
  for (const Word& p : parts) r.insert(r.end(), p.begin(), p.end());
  return r;
}

Word free_reduce(const Word& w) {
  Word r;
  for (int x : w) {
    if (!r.empty() && r.back() == -x)
      r.pop_back();
    else
      r.push_back(x);
  }
  return r;
}

namespace {

Word slice(const Word& w, std::size_t from, std::size_t to) {
  return Word(w.begin() + static_cast<std::ptrdiff_t>(from),
              w.begin() + static_cast<std::ptrdiff_t>(to));
}

// Conjugates every word of the basis by k: w <- k^-1 w k.
void conjugate(CanonicalBasis& basis, const Word& k) {
  const Word ki = inverse(k);
  for (auto* list : {&basis.a, &basis.b})
    for (Word& w : *list) w = free_reduce(concat({ki, w, k}));
}

}  // namespace

CanonicalBasis canonical_basis(const Word& relation) {
  std::map<int, int> count;
  for (int x : relation) {
    if (x == 0) throw InvalidInput("canonical_basis: letter 0 in the relation");
    ++count[x];
  }
  for (const auto& [x, c] : count)
    if (c != 1 || count.find(-x) == count.end() || count.at(-x) != 1)
      throw InvalidInput(fmt::format(
          "canonical_basis: letter {} appears {} times and its inverse {} times; a surface "
          "relation has each once",
          x, c, count.count(-x) ? count.at(-x) : 0));
  CanonicalBasis basis;
  Word rest = relation;
  while (!rest.empty()) {
    // Among all rotations W = x A y B x^-1 C y^-1 D of the rest, the one whose new words and
    // conjugations are shortest (an already canonical block x y x^-1 y^-1 costs nothing), so the
    // generators stay short words and their matrices small.
    const std::size_t n = rest.size();
    std::size_t best_start = n, best_j = 0;
    std::size_t best_cost = std::numeric_limits<std::size_t>::max();
    for (std::size_t start = 0; start < n; ++start) {
      const Word w = concat({slice(rest, start, n), slice(rest, 0, start)});
      const auto xi = static_cast<std::size_t>(std::find(w.begin(), w.end(), -w[0]) - w.begin());
      for (std::size_t j = 1; j < xi; ++j) {
        const auto yi =
            static_cast<std::size_t>(std::find(w.begin(), w.end(), -w[j]) - w.begin());
        if (yi < xi) continue;  // y^-1 also between x and x^-1: not linked with x
        const std::size_t a = j - 1, bl = xi - j - 1, c = yi - xi - 1;
        const std::size_t rotation = std::min(start, n - start);
        const std::size_t cost = (3 * a + 2 * bl + c + 2) +
                                 2 * basis.a.size() * (rotation + a + bl + c);
        if (cost < best_cost) {
          best_cost = cost;
          best_start = start;
          best_j = j;
        }
      }
    }
    if (best_start == n)
      throw InvalidInput("canonical_basis: no two linked letters; not a surface relation");
    const std::size_t start = best_start, j = best_j;
    // rest = P S, w = S P: conjugate the finished words by the shorter of P and S^-1.
    const Word P = slice(rest, 0, start), S = slice(rest, start, n);
    conjugate(basis, P.size() <= S.size() ? P : inverse(S));
    const Word w = concat({S, P});
    const int x = w[0], y = w[j];
    const auto xi = static_cast<std::size_t>(std::find(w.begin(), w.end(), -x) - w.begin());
    const auto yi = static_cast<std::size_t>(std::find(w.begin(), w.end(), -y) - w.begin());
    const Word A = slice(w, 1, j), B = slice(w, j + 1, xi), C = slice(w, xi + 1, yi),
               D = slice(w, yi + 1, w.size());
    conjugate(basis, concat({C, B, A}));
    basis.a.push_back(free_reduce(concat({inverse(A), inverse(B), inverse(C), {x}, A})));
    basis.b.push_back(free_reduce(concat({{y}, B, A})));
    rest = free_reduce(concat({D, C, B, A}));
    // Cyclic reduction: rest = s M s^-1 is conjugate to M.
    while (rest.size() >= 2 && rest.front() == -rest.back()) {
      conjugate(basis, {rest.front()});
      rest = slice(rest, 1, rest.size() - 1);
    }
  }
  return basis;
}

}  // namespace ricci
