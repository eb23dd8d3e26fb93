#include "ricci/layout/fundamental_polygon.hpp"

#include <cmath>
#include <numbers>

namespace ricci {

namespace {

using C = std::complex<long double>;

C to_klein(C z) { return static_cast<long double>(2) * z / (static_cast<long double>(1) + std::norm(z)); }
C to_poincare(C k) { return k / (static_cast<long double>(1) + std::sqrt(std::max(0.0L, 1 - std::norm(k)))); }
long double cross(C a, C b) { return a.real() * b.imag() - a.imag() * b.real(); }

// Parameters (t, u) of the intersection p + t (q - p) = a + u (b - a), when the lines cross.
bool intersect(C p, C q, C a, C b, long double& t, long double& u) {
  const C r = q - p, s = b - a;
  const long double d = cross(r, s);
  if (d == 0) return false;
  t = cross(a - p, s) / d;
  u = cross(a - p, r) / d;
  return true;
}

}  // namespace

std::vector<C> klein_corners(const FundamentalPolygon& p) {
  std::vector<C> k;
  for (C c : p.corners) k.push_back(to_klein(c));
  return k;
}

bool contains_klein(const std::vector<C>& k, C x) {
  bool in = false;
  const std::size_t n = k.size();
  if (n == 0) return false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const C a = k[i], b = k[j];
    if ((a.imag() > x.imag()) != (b.imag() > x.imag()) &&
        x.real() < (b.real() - a.real()) * (x.imag() - a.imag()) / (b.imag() - a.imag()) + a.real())
      in = !in;
  }
  return in;
}

namespace {

// A point inside P (the area centroid in the Klein model, else a corner pushed inwards along the
// bisector of its angle); false if none of them is.
bool find_inside(FundamentalPolygon& P) {
  const std::vector<C> k = klein_corners(P);
  const std::size_t n = k.size();
  C area_centroid(0);
  long double area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const long double w = cross(k[i], k[(i + 1) % n]);
    area += w;
    area_centroid += w * (k[i] + k[(i + 1) % n]);
  }
  std::vector<C> candidates;
  if (area != 0) candidates.push_back(area_centroid / (3 * area));
  candidates.push_back(C(0));  // the centre, for a centred polygon
  for (std::size_t i = 0; i < n; ++i)
    for (long double s : {1e-3L, 1e-6L})
      candidates.push_back(k[i] + s * ((k[(i + 1) % n] - k[i]) + (k[(i + n - 1) % n] - k[i])));
  for (C c : candidates)
    if (contains_klein(k, c)) {
      P.inside = to_poincare(c);
      return true;
    }
  return false;
}

}  // namespace

FundamentalPolygon canonical_polygon(const std::vector<MobiusL>& gens) {
  FundamentalPolygon P;
  std::vector<MobiusL> letters;  // m_0 ... m_{4g-1}
  std::vector<int> partner;
  for (std::size_t i = 0; i + 1 < gens.size(); i += 2) {
    const std::size_t k = letters.size();
    letters.push_back(gens[i]);
    letters.push_back(gens[i + 1]);
    letters.push_back(inverse_det1(gens[i]));
    letters.push_back(inverse_det1(gens[i + 1]));
    partner.push_back(static_cast<int>(k + 2));
    partner.push_back(static_cast<int>(k + 3));
    partner.push_back(static_cast<int>(k));
    partner.push_back(static_cast<int>(k + 1));
  }
  const std::size_t n = letters.size();
  std::vector<MobiusL> prefix{MobiusL::Identity()};
  for (std::size_t k = 0; k < n; ++k) prefix.push_back(prefix.back() * letters[k]);
  for (std::size_t k = 0; k < n; ++k) P.corners.push_back(act(prefix[k], C(0)));
  P.partner = partner;
  for (std::size_t k = 0; k < n; ++k) {
    const auto j = static_cast<std::size_t>(partner[k]);
    P.pairing.push_back(prefix[k] * letters[k] * inverse_det1(prefix[j]));
  }
  // Simple: no two non-adjacent sides meet, and adjacent ones only at their common corner.
  const std::vector<C> k = klein_corners(P);
  P.simple = n >= 3;
  for (std::size_t i = 0; i < n && P.simple; ++i)
    for (std::size_t j = i + 1; j < n && P.simple; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      long double t = 0, u = 0;
      if (!intersect(k[i], k[(i + 1) % n], k[j], k[(j + 1) % n], t, u)) continue;
      const long double e = adjacent ? 1e-12L : -1e-12L;  // adjacent sides may touch at the end
      if (t > e && t < 1 - e && u > e && u < 1 - e) P.simple = false;
    }
  if (P.simple) P.simple = find_inside(P);
  return P;
}

bool contains(const FundamentalPolygon& polygon, C z) {
  return contains_klein(klein_corners(polygon), to_klein(z));
}

std::optional<MobiusL> locate(const FundamentalPolygon& polygon, C z, int max_steps) {
  return locate(polygon, klein_corners(polygon), z, max_steps);
}

std::optional<MobiusL> locate(const FundamentalPolygon& polygon, const std::vector<C>& k, C z,
                              int max_steps) {
  if (!polygon.simple || k.size() != polygon.corners.size()) return std::nullopt;
  const std::size_t n = k.size();
  MobiusL g = MobiusL::Identity();
  C start = to_klein(polygon.inside), target = to_klein(z);
  int entered = -1;  // the side the walk came in through
  for (int step = 0; step <= max_steps; ++step) {
    // The first side the segment start -> target leaves P through.
    long double best_t = 2;
    int side = -1;
    for (std::size_t i = 0; i < n; ++i) {
      if (static_cast<int>(i) == entered) continue;
      long double t = 0, u = 0;
      if (!intersect(start, target, k[i], k[(i + 1) % n], t, u)) continue;
      if (t > 1e-15L && t <= 1 && u >= 0 && u <= 1 && t < best_t) {
        best_t = t;
        side = static_cast<int>(i);
      }
    }
    if (side < 0) return g;  // target inside (or on the boundary)
    const MobiusL& back = polygon.pairing[static_cast<std::size_t>(polygon.partner[static_cast<std::size_t>(side)])];
    const C exit = start + best_t * (target - start);
    start = to_klein(act(back, to_poincare(exit)));
    target = to_klein(act(back, to_poincare(target)));
    g = back * g;
    entered = polygon.partner[static_cast<std::size_t>(side)];
  }
  return std::nullopt;
}

FundamentalPolygon centred(const FundamentalPolygon& polygon, MobiusL* move) {
  // The fixed point of "move the corners' Klein mean to 0", a centre of the corner set.
  FundamentalPolygon P = polygon;
  MobiusL M = MobiusL::Identity();
  for (int round = 0; round < 50; ++round) {
    C mean(0);
    for (C c : P.corners) mean += to_klein(c);
    mean /= static_cast<long double>(P.corners.size());
    const C p = to_poincare(mean);
    if (std::abs(p) < 1e-15L) break;
    MobiusL T;
    T << C(1), -p, -std::conj(p), C(1);
    T /= std::sqrt(1.0L - std::norm(p));
    for (C& c : P.corners) c = act(T, c);
    M = T * M;
  }
  const MobiusL Mi = inverse_det1(M);
  for (MobiusL& t : P.pairing) t = M * t * Mi;
  if (P.simple) P.simple = find_inside(P);
  if (move) *move = M;
  return P;
}

long double polygon_angle_sum(const FundamentalPolygon& polygon) {
  const std::vector<std::complex<long double>>& corners = polygon.corners;
  const std::size_t n = corners.size();
  long double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::complex<long double> p = corners[k];
    // Move p to 0: the geodesics to the neighbours become straight rays.
    auto to_origin = [&](std::complex<long double> z) {
      return (z - p) / (static_cast<long double>(1) - std::conj(p) * z);
    };
    const std::complex<long double> prev = to_origin(corners[(k + n - 1) % n]);
    const std::complex<long double> next = to_origin(corners[(k + 1) % n]);
    long double turn = std::arg(prev / next);
    if (turn < 0) turn += 2 * std::numbers::pi_v<long double>;
    sum += turn;
  }
  return sum;
}

}  // namespace ricci
