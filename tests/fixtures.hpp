// Small synthetic meshes with known topology and geometry, for tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include "ricci/geometry/triangle.hpp"
#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci::test {

// Planar (n+1) x (m+1) grid on [0, w] x [0, h], two ccw triangles per cell: a disk.
inline TriangleMesh grid(int n, int m, double w = 1.0, double h = 1.0) {
  TriangleMesh mesh;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) mesh.positions.emplace_back(w * i / n, h * j / m, 0.0);
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

// Torus of revolution with radii R > r, n x m quads split into triangles, outward normals.
inline TriangleMesh torus(int n, int m, double R = 2.0, double r = 1.0) {
  TriangleMesh mesh;
  const double two_pi = 2 * std::numbers::pi;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = two_pi * i / n, v = two_pi * j / m;
      mesh.positions.emplace_back((R + r * std::cos(v)) * std::cos(u),
                                  (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [n, m](int i, int j) { return ((j + m) % m) * n + (i + n) % n; };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

// A strip r in [1, 2] winding `turns` times about the z axis, rising slowly (z = 0.05 t): a disk
// whose free-boundary flattening is close to its projection, which overlaps itself once
// turns > 1.
inline TriangleMesh spiral_ramp(double turns, int steps) {
  TriangleMesh s;
  for (int j = 0; j <= steps; ++j) {
    const double t = 2 * std::numbers::pi * turns * j / steps;
    for (double r : {1.0, 1.5, 2.0})
      s.positions.emplace_back(r * std::cos(t), r * std::sin(t), 0.05 * t);
  }
  for (int j = 0; j < steps; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i, b = a + 1, c = a + 3, d = a + 4;
      s.triangles.push_back({a, b, d});
      s.triangles.push_back({a, d, c});
    }
  return s;
}

// Regular tetrahedron, outward orientation: a sphere with 4 vertices.
inline TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return mesh;
}

// The unit square (12 x 12 grid) with two square holes swapped by the half-turn about its
// centre: genus 0 with three boundaries (a pair of pants).
inline TriangleMesh square_with_two_holes() {
  TriangleMesh m = grid(12, 12);
  std::vector<Triangle> kept;
  for (const Triangle& t : m.triangles) {
    const Vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3;
    const bool hole1 = c.x() > 0.25 && c.x() < 0.42 && c.y() > 0.25 && c.y() < 0.42;
    const bool hole2 = c.x() > 0.58 && c.x() < 0.75 && c.y() > 0.58 && c.y() < 0.75;
    if (!hole1 && !hole2) kept.push_back(t);
  }
  m.triangles = kept;
  return m;
}

// Reference cotangent of the angle opposite l[i] of a valid Euclidean triangle: the law of
// cosines over Heron's area in long double, the numerator b^2 + c^2 - a^2 formed as
// (b - a)(b + a) + c^2 with b the side nearer a (the difference then exact, by Sterbenz), the
// area from the sorted sides (the needle-stable form). Independent of euclidean_cotangent's
// half-angle law.
inline long double reference_cotangent(const Lengths3& l, int i) {
  const long double a = l[i], b0 = l[(i + 1) % 3], c0 = l[(i + 2) % 3];
  const bool b_nearer = std::abs(b0 - a) <= std::abs(c0 - a);
  const long double b = b_nearer ? b0 : c0, c = b_nearer ? c0 : b0;
  std::array<long double, 3> s = {a, b0, c0};
  std::sort(s.begin(), s.end(), std::greater<>());
  const long double x = s[0], y = s[1], z = s[2];
  const long double area4 =
      std::sqrt((x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z)));
  return ((b - a) * (b + a) + c * c) / area4;
}

}  // namespace ricci::test
