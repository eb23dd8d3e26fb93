#include "ricci/topology/surface_word.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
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
    // Find a rotation W = x A y B x^-1 C y^-1 D.
    bool found = false;
    const std::size_t n = rest.size();
    for (std::size_t start = 0; start < n && !found; ++start) {
      Word w = concat({slice(rest, start, n), slice(rest, 0, start)});
      const int x = w[0];
      const auto xi = static_cast<std::size_t>(std::find(w.begin(), w.end(), -x) - w.begin());
      for (std::size_t j = 1; j < xi && !found; ++j) {
        const int y = w[j];
        const auto yi = static_cast<std::size_t>(std::find(w.begin(), w.end(), -y) - w.begin());
        if (yi < xi) continue;  // y^-1 also between x and x^-1: not linked with x
        found = true;
        const Word P = slice(rest, 0, start);  // rest = P w', w = w' P: W = P^-1 rest P
        conjugate(basis, P);
        const Word A = slice(w, 1, j), B = slice(w, j + 1, xi), C = slice(w, xi + 1, yi),
                   D = slice(w, yi + 1, w.size());
        const Word K = concat({C, B, A});
        conjugate(basis, K);
        basis.a.push_back(free_reduce(concat({inverse(A), inverse(B), inverse(C), {x}, A})));
        basis.b.push_back(free_reduce(concat({{y}, B, A})));
        rest = free_reduce(concat({D, C, B, A}));
        // Cyclic reduction: rest = s M s^-1 is conjugate to M.
        while (rest.size() >= 2 && rest.front() == -rest.back()) {
          conjugate(basis, {rest.front()});
          rest = slice(rest, 1, rest.size() - 1);
        }
      }
    }
    if (!found)
      throw InvalidInput("canonical_basis: no two linked letters; not a surface relation");
  }
  return basis;
}

}  // namespace ricci
