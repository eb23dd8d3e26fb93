#include "ricci/quality/distortion.hpp"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "ricci/error.hpp"

namespace ricci {
namespace {

// (sin, cos) of the angle between a and b, scaled alike by a positive factor that keeps the
// products below within range: |a x b| and a . b over the larger of the two.
std::pair<double, double> sine_cosine(double cross, double dot) {
  const double m = std::max(std::abs(cross), std::abs(dot));
  if (!(m > 0)) return {0.0, 1.0};  // both underflowed: angle 0, as atan2(0, 0)
  return {cross / m, dot / m};
}

// |angle(A, B) - angle(a, b)| from one atan2: with (s, c) and (s', c') the scaled sines and
// cosines, the difference is atan2(s c' - c s', c c' + s s') (both angles lie in [0, pi]).
double angle_difference(const Eigen::Vector3d& A, const Eigen::Vector3d& B, const Vec2& a,
                        const Vec2& b) {
  const auto [s3, c3] = sine_cosine(A.cross(B).norm(), A.dot(B));
  const auto [s2, c2] = sine_cosine(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
  return std::abs(std::atan2(s3 * c2 - c3 * s2, c3 * c2 + s3 * s2));
}

}  // namespace

Distortion measure_distortion(const TriangleMesh& mesh, std::span<const Vec2> uv) {
  return measure_distortion(mesh.positions, mesh.triangles, uv);
}

Distortion measure_distortion(std::span<const Vec3> positions, std::span<const Triangle> triangles,
                              std::span<const Vec2> uv) {
  const int nf = static_cast<int>(triangles.size());
  if (uv.size() != 3 * static_cast<std::size_t>(nf))
    throw InvalidInput(
        fmt::format("measure_distortion: {} image points for {} faces (need 3 "
                    "per face)",
                    uv.size(), nf));
  Distortion d;
  d.face_qc.assign(static_cast<std::size_t>(nf), std::numeric_limits<double>::infinity());
  std::vector<double> log_ratio(static_cast<std::size_t>(nf), 0.0),
      area(static_cast<std::size_t>(nf), 0.0);
  std::vector<std::array<double, 3>> angle_error(static_cast<std::size_t>(nf));
  enum : char { flipped = 1, degenerate = 2 };
  std::vector<char> flags(static_cast<std::size_t>(nf), 0);
  // Faces in parallel; the sums then in face order, as a serial loop would form them.
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      const auto fi = static_cast<std::size_t>(f);
      const Triangle& t = triangles[fi];
      const Vec3 &p0 = positions[t[0]], &p1 = positions[t[1]], &p2 = positions[t[2]];
      const Vec3 e1 = p1 - p0, e2 = p2 - p0;
      const double a3 = e1.cross(e2).norm() / 2;
      const Vec2 q0 = uv[3 * fi], q1 = uv[3 * fi + 1], q2 = uv[3 * fi + 2];
      const Vec2 f1 = q1 - q0, f2 = q2 - q0;
      const double a2 = (f1.x() * f2.y() - f1.y() * f2.x()) / 2;  // signed
      if (a2 < 0) flags[fi] |= flipped;
      if (!(a3 > 0) || a2 == 0 || !std::isfinite(a2)) {
        flags[fi] |= degenerate;
        continue;
      }
      // Input triangle in an orthonormal frame of its plane: columns of P are e1, e2.
      const Vec3 x = e1.normalized();
      const Vec3 y = (e2 - e2.dot(x) * x).normalized();
      Eigen::Matrix2d P, Q;
      P << e1.norm(), e2.dot(x), 0, e2.dot(y);
      Q << f1.x(), f2.x(), f1.y(), f2.y();
      const Eigen::Matrix2d J = Q * P.inverse();
      // Singular values of a 2x2 matrix without cancellation: with E, F, G, H the conformal and
      // anti-conformal parts, s1 = Q + R and s2 = |Q - R| (Q = |(E, H)|, R = |(F, G)|).
      const double E = (J(0, 0) + J(1, 1)) / 2, F = (J(0, 0) - J(1, 1)) / 2;
      const double G = (J(1, 0) + J(0, 1)) / 2, H = (J(1, 0) - J(0, 1)) / 2;
      const double Qn = std::hypot(E, H), Rn = std::hypot(F, G);
      const double s1 = Qn + Rn, s2 = std::abs(Qn - Rn);
      d.face_qc[fi] = s2 > 0 ? s1 / s2 : std::numeric_limits<double>::infinity();
      area[fi] = a3;
      log_ratio[fi] = std::log(std::abs(a2) / a3);
      const Vec3 in[3] = {p0, p1, p2};
      const Vec2 out[3] = {q0, q1, q2};
      for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        angle_error[fi][static_cast<std::size_t>(k)] =
            angle_difference(in[i] - in[k], in[j] - in[k], out[i] - out[k], out[j] - out[k]);
      }
    }
  });
  double total_area = 0, qc_sum = 0, angle_sum = 0;
  int corners = 0;
  d.qc_max = 1;
  for (std::size_t f = 0; f < static_cast<std::size_t>(nf); ++f) {
    if (flags[f] & flipped) ++d.flipped_faces;
    if (flags[f] & degenerate) {
      ++d.degenerate_faces;
      continue;
    }
    const double qc = d.face_qc[f];
    d.qc_max = std::max(d.qc_max, qc);
    qc_sum += qc * area[f];
    total_area += area[f];
    for (const double err : angle_error[f]) {
      angle_sum += err;
      d.angle_max = std::max(d.angle_max, err);
      ++corners;
    }
  }
  if (total_area > 0) {
    d.qc_mean = qc_sum / total_area;
    double mean = 0;
    for (int f = 0; f < nf; ++f) mean += area[f] * log_ratio[f];
    mean /= total_area;
    double var = 0;
    for (int f = 0; f < nf; ++f) var += area[f] * std::pow(log_ratio[f] - mean, 2);
    d.log_area_std = std::sqrt(var / total_area);
  }
  if (corners > 0) d.angle_mean = angle_sum / corners;
  return d;
}

}  // namespace ricci
