// The input surface rendered with the map's conformal checkerboard: a small software rasterizer
// (orthographic camera, z-buffer, Lambert shading) that paints each pixel by the check of its
// interpolated image point, so a conformal map shows as square checks on the surface.
//
// Camera: looks along -d, d the axis of least spread of the vertices (the normal of their best
// fitting plane: a face scan is seen from the front) unless given; the mesh is fitted into the
// image with a margin. Texture: checks of side 1 / checks_across of the larger extent of the
// image points, coloured by (floor(u / s) + floor(v / s)) mod 2 (or lattice cells, below); the
// image point is interpolated
// linearly in screen space, which is exact for an orthographic camera. Shading: |n . d| (two
// sided) with ambient 0.25.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major from the top, 3 bytes per pixel
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                               static_cast<std::size_t>(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

struct CheckerOptions {
  int width = 800, height = 800;
  int checks_across = 16;
  std::optional<Vec3> view;  // direction towards the viewer; default: least-spread axis
  // A flat torus's lattice in the image plane (its deck translations): the checks are then cells of the lattice subdivided checks_across
  // times along the first period and round(checks_across h / |w1|) times across it (h the
  // lattice's height over w1), so the pattern continues across the seams; square when the lattice
  // is rectangular and the counts fit.
  std::optional<std::array<Vec2, 2>> lattice;
  std::array<std::uint8_t, 3> dark = {40, 60, 150}, light = {235, 235, 225},
                              background = {255, 255, 255};
};

// Precondition: corner_uv has 3 entries per triangle. Throws InvalidInput otherwise, for a
// non-finite position or image point (naming the vertex or face), or for a size outside
// [16, 8192].
Image render_checkerboard(const TriangleMesh& mesh, const std::vector<Vec2>& corner_uv,
                          const CheckerOptions& options = {});

// PNG through stb_image_write, written atomically (temporary file, then rename). Throws IOError.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace ricci
