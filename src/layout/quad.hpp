// Internal: binary128 arithmetic (GCC's __float128 and libquadmath, which ship with the
// compiler) as a class, so that std::complex<Q> and generic code find its functions by
// argument-dependent lookup, and a 2 x 2 matrix that works for any scalar (Eigen has no
// NumTraits for it). Used where long double runs out: the holonomies and the metric polish of
// high-genus surfaces whose group relation amplifies rounding by 1e11 (adis16480, genus 24).
#pragma once

#include <quadmath.h>

#include <complex>

namespace ricci::quad {

struct Q {
  __float128 v = 0;
  Q() = default;
  Q(__float128 x) : v(x) {}  // NOLINT: implicit, like a builtin
  Q(double x) : v(x) {}      // NOLINT
  Q(long double x) : v(x) {}  // NOLINT
  Q(int x) : v(x) {}         // NOLINT
  explicit operator double() const { return static_cast<double>(v); }
  explicit operator long double() const { return static_cast<long double>(v); }
  Q& operator+=(Q o) { v += o.v; return *this; }
  Q& operator-=(Q o) { v -= o.v; return *this; }
  Q& operator*=(Q o) { v *= o.v; return *this; }
  Q& operator/=(Q o) { v /= o.v; return *this; }
  Q operator-() const { return Q(-v); }
};
inline Q operator+(Q a, Q b) { return Q(a.v + b.v); }
inline Q operator-(Q a, Q b) { return Q(a.v - b.v); }
inline Q operator*(Q a, Q b) { return Q(a.v * b.v); }
inline Q operator/(Q a, Q b) { return Q(a.v / b.v); }
inline bool operator<(Q a, Q b) { return a.v < b.v; }
inline bool operator>(Q a, Q b) { return a.v > b.v; }
inline bool operator<=(Q a, Q b) { return a.v <= b.v; }
inline bool operator>=(Q a, Q b) { return a.v >= b.v; }
inline bool operator==(Q a, Q b) { return a.v == b.v; }
inline bool operator!=(Q a, Q b) { return a.v != b.v; }
inline Q sqrt(Q a) { return Q(sqrtq(a.v)); }
inline Q abs(Q a) { return Q(fabsq(a.v)); }
inline Q atan2(Q y, Q x) { return Q(atan2q(y.v, x.v)); }
inline Q atan(Q a) { return Q(atanq(a.v)); }
inline Q cos(Q a) { return Q(cosq(a.v)); }
inline Q sin(Q a) { return Q(sinq(a.v)); }
inline Q tanh(Q a) { return Q(tanhq(a.v)); }
inline Q sinh(Q a) { return Q(sinhq(a.v)); }
inline Q asinh(Q a) { return Q(asinhq(a.v)); }
inline Q exp(Q a) { return Q(expq(a.v)); }
inline bool isfinite(Q a) { return finiteq(a.v) != 0; }

// [[a, b], [c, d]] over complex<S>, for S = long double or Q.
template <class S>
struct Mat2 {
  using C = std::complex<S>;
  C a, b, c, d;
  static Mat2 identity() { return {C(1), C(0), C(0), C(1)}; }
  Mat2 operator*(const Mat2& o) const {
    return {a * o.a + b * o.c, a * o.b + b * o.d, c * o.a + d * o.c, c * o.b + d * o.d};
  }
  Mat2 inverse_det1() const { return {d, -b, -c, a}; }  // exact for determinant 1
  C act(C z) const { return (a * z + b) / (c * z + d); }
};

}  // namespace ricci::quad
