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
  // Faces in fixed blocks of 4096 (the same blocks for any thread count), each
  // block's sums formed in face order and the blocks' combined in block order: the result does
  // not depend on the number of threads. The spread of log(area ratio) combines the blocks'
  // weighted means and squared deviations (Chan, Golub and LeVeque 1979):
  //     A = A_a + A_b,  mean = mean_a + delta A_b / A,  M2 = M2_a + M2_b + delta^2 A_a A_b / A.
  constexpr int block = 4096;
  struct Sums {
    int flipped = 0, degenerate = 0, corners = 0;
    double qc_max = 1, qc_sum = 0, angle_sum = 0, angle_max = 0;
    double area = 0, log_mean = 0, log_m2 = 0;  // weighted mean and squared deviations
  };
  std::vector<Sums> sums(static_cast<std::size_t>((nf + block - 1) / block));
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, sums.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& blocks) {
        for (std::size_t bi = blocks.begin(); bi != blocks.end(); ++bi) {
          Sums b;
          std::vector<double> log_ratio(block), area(block);  // on the heap: any caller's stack
          int kept = 0;
          const int first = static_cast<int>(bi) * block, last = std::min(nf, first + block);
          for (int f = first; f != last; ++f) {
            const auto fi = static_cast<std::size_t>(f);
            const Triangle& t = triangles[fi];
            const Vec3 &p0 = positions[t[0]], &p1 = positions[t[1]], &p2 = positions[t[2]];
            const Vec3 e1 = p1 - p0, e2 = p2 - p0;
            const double a3 = e1.cross(e2).norm() / 2;
            const Vec2 q0 = uv[3 * fi], q1 = uv[3 * fi + 1], q2 = uv[3 * fi + 2];
            const Vec2 f1 = q1 - q0, f2 = q2 - q0;
            const double a2 = (f1.x() * f2.y() - f1.y() * f2.x()) / 2;  // signed
            if (a2 < 0) ++b.flipped;
            if (!(a3 > 0) || a2 == 0 || !std::isfinite(a2)) {
              ++b.degenerate;
              continue;
            }
            // Input triangle in an orthonormal frame of its plane: columns of P are e1, e2.
            const Vec3 x = e1.normalized();
            const Vec3 y = (e2 - e2.dot(x) * x).normalized();
            Eigen::Matrix2d P, Q;
            P << e1.norm(), e2.dot(x), 0, e2.dot(y);
            Q << f1.x(), f2.x(), f1.y(), f2.y();
            const Eigen::Matrix2d J = Q * P.inverse();
            // Singular values of a 2x2 matrix without cancellation: with E, F, G, H the conformal
            // and anti-conformal parts, s1 = Q + R and s2 = |Q - R| (Q = |(E, H)|, R = |(F, G)|).
            const double E = (J(0, 0) + J(1, 1)) / 2, F = (J(0, 0) - J(1, 1)) / 2;
            const double G = (J(1, 0) + J(0, 1)) / 2, H = (J(1, 0) - J(0, 1)) / 2;
            const double Qn = std::hypot(E, H), Rn = std::hypot(F, G);
            const double s1 = Qn + Rn, s2 = std::abs(Qn - Rn);
            const double qc = s2 > 0 ? s1 / s2 : std::numeric_limits<double>::infinity();
            d.face_qc[fi] = qc;
            b.qc_max = std::max(b.qc_max, qc);
            b.qc_sum += qc * a3;
            b.area += a3;
            area[kept] = a3;
            log_ratio[kept++] = std::log(std::abs(a2) / a3);
            const Vec3 in[3] = {p0, p1, p2};
            const Vec2 out[3] = {q0, q1, q2};
            for (int k = 0; k < 3; ++k) {
              const int i = (k + 1) % 3, j = (k + 2) % 3;
              const double err =
                  angle_difference(in[i] - in[k], in[j] - in[k], out[i] - out[k], out[j] - out[k]);
              b.angle_sum += err;
              b.angle_max = std::max(b.angle_max, err);
              ++b.corners;
            }
          }
          if (b.area > 0) {
            for (int k = 0; k < kept; ++k) b.log_mean += area[k] * log_ratio[k];
            b.log_mean /= b.area;
            for (int k = 0; k < kept; ++k)
              b.log_m2 += area[k] * std::pow(log_ratio[k] - b.log_mean, 2);
          }
          sums[bi] = b;
        }
      });
  double total_area = 0, qc_sum = 0, angle_sum = 0, log_mean = 0, log_m2 = 0;
  int corners = 0;
  d.qc_max = 1;
  for (const Sums& b : sums) {
    d.flipped_faces += b.flipped;
    d.degenerate_faces += b.degenerate;
    d.qc_max = std::max(d.qc_max, b.qc_max);
    qc_sum += b.qc_sum;
    angle_sum += b.angle_sum;
    d.angle_max = std::max(d.angle_max, b.angle_max);
    corners += b.corners;
    if (b.area > 0) {
      const double combined = total_area + b.area, delta = b.log_mean - log_mean;
      log_mean += delta * b.area / combined;
      log_m2 += b.log_m2 + delta * delta * total_area * b.area / combined;
      total_area = combined;
    }
  }
  if (total_area > 0) {
    d.qc_mean = qc_sum / total_area;
    d.log_area_std = std::sqrt(log_m2 / total_area);
  }
  if (corners > 0) d.angle_mean = angle_sum / corners;
  return d;
}

}  // namespace ricci
