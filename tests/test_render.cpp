// Pictures (render/): the checkerboard rasterizer shows a conformal map as square checks and an
// anisotropic one as stretched checks, keeps the nearest surface, and writes PNGs that read back
// pixel for pixel; the domain SVG colours faces by K, marks inverted faces, the boundary and
// the seams, and sizes its scale bar.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/render/checkerboard.hpp"
#include "ricci/render/domain_svg.hpp"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

namespace ricci {
namespace {

std::vector<Vec2> corners_of(const TriangleMesh& m, double sx, double sy) {
  std::vector<Vec2> uv;
  for (const Triangle& t : m.triangles)
    for (int v : t) uv.emplace_back(sx * m.positions[static_cast<std::size_t>(v)].x(), sy * m.positions[static_cast<std::size_t>(v)].y());
  return uv;
}

bool dark(const Image& img, int x, int y) { return img.at(x, y)[2] > img.at(x, y)[0] + 40; }

// Lengths of the runs of equal check colour along a row (or column), ignoring the first and last
// (cut by the picture's margin) and the background.
std::vector<int> runs(const Image& img, bool along_x, int at) {
  std::vector<int> lengths;
  int run = 0, n = along_x ? img.width : img.height;
  int prev = -1;
  for (int i = 0; i < n; ++i) {
    const int x = along_x ? i : at, y = along_x ? at : i;
    const auto p = img.at(x, y);
    const bool background = p[0] == 255 && p[1] == 255 && p[2] == 255;
    const int c = background ? -1 : dark(img, x, y);
    if (c != prev) {
      if (prev >= 0) lengths.push_back(run);
      run = 0;
      prev = c;
    }
    ++run;
  }
  if (lengths.size() >= 2) lengths = std::vector<int>(lengths.begin() + 1, lengths.end());
  return lengths;
}

// Looking down the z axis at size x size pixels.
CheckerOptions head_on(int size, int checks) {
  CheckerOptions o;
  o.width = o.height = size;
  o.checks_across = checks;
  o.view = Vec3(0, 0, 1);
  return o;
}

double mean(const std::vector<int>& v) {
  double s = 0;
  for (int x : v) s += x;
  return s / static_cast<double>(v.size());
}

TEST(Checkerboard, ConformalMapShowsSquareChecks) {
  const TriangleMesh m = test::grid(10, 10);  // the unit square in z = 0
  const Image img = render_checkerboard(m, corners_of(m, 1, 1), head_on(400, 8));
  const std::vector<int> row = runs(img, true, 200), col = runs(img, false, 200);
  ASSERT_GE(row.size(), 7u);
  ASSERT_GE(col.size(), 7u);
  // 8 checks over the square's 400 / 1.1 pixels: 45.5 each, equal along both axes.
  EXPECT_NEAR(mean(row), 400 / 1.1 / 8, 1.5);
  EXPECT_NEAR(mean(row) / mean(col), 1.0, 0.02);
  for (int r : row) EXPECT_NEAR(r, 400 / 1.1 / 8, 2);
}

TEST(Checkerboard, AnisotropicMapShowsStretchedChecks) {
  const TriangleMesh m = test::grid(10, 10);
  const Image img = render_checkerboard(m, corners_of(m, 2, 1), head_on(400, 8));  // u = 2x: K = 2
  EXPECT_NEAR(mean(runs(img, true, 200)) / mean(runs(img, false, 200)), 0.5, 0.02);
}

TEST(Checkerboard, TheNearestSurfaceIsDrawn) {
  // Two unit squares, at z = 0 (image point 0: dark check) and z = 1 (image point 0.9 with one
  // check across the extent 0.8: light).
  TriangleMesh m;
  for (double z : {0.0, 1.0}) {
    const int b = m.num_vertices();
    for (const Vec2& p : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)}) m.positions.emplace_back(p.x(), p.y(), z);
    m.triangles.push_back({b, b + 1, b + 2});
    m.triangles.push_back({b, b + 2, b + 3});
  }
  std::vector<Vec2> uv(12, Vec2(0.1, 0.1));
  for (std::size_t c = 6; c < 12; ++c) uv[c] = Vec2(0.9, 0.1);
  CheckerOptions o = head_on(64, 1);
  EXPECT_FALSE(dark(render_checkerboard(m, uv, o), 32, 32));  // seen from above: z = 1
  o.view = Vec3(0, 0, -1);
  EXPECT_TRUE(dark(render_checkerboard(m, uv, o), 32, 32));  // from below: z = 0
}

TEST(Checkerboard, LatticeChecksContinueAcrossTheSeams) {
  // The unit square as a torus with lattice Z + Z i: image points shifted by a lattice vector
  // give the same picture.
  const TriangleMesh m = test::grid(10, 10);
  CheckerOptions o = head_on(128, 4);
  o.lattice = std::array<Vec2, 2>{Vec2(1, 0), Vec2(0, 1)};
  std::vector<Vec2> uv = corners_of(m, 1, 1), shifted = uv;
  for (Vec2& p : shifted) p += Vec2(3, -2);
  EXPECT_EQ(render_checkerboard(m, uv, o).rgb, render_checkerboard(m, shifted, o).rgb);
  o.lattice = std::array<Vec2, 2>{Vec2(1, 0), Vec2(2, 0)};
  EXPECT_THROW(render_checkerboard(m, uv, o), InvalidInput);
}

TEST(Checkerboard, RefusesBadInputNamingTheFace) {
  const TriangleMesh m = test::grid(2, 2);
  EXPECT_THROW(render_checkerboard(m, std::vector<Vec2>(3), {}), InvalidInput);
  std::vector<Vec2> uv = corners_of(m, 1, 1);
  uv[4] = Vec2(std::nan(""), 0);
  try {
    render_checkerboard(m, uv, {});
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("face 1"), std::string::npos) << e.what();
  }
  CheckerOptions o;
  o.width = 4;
  EXPECT_THROW(render_checkerboard(m, corners_of(m, 1, 1), o), InvalidInput);
}

TEST(Png, RoundTripsPixelForPixel) {
  const TriangleMesh m = test::grid(6, 6);
  CheckerOptions o;
  o.width = 96;
  o.height = 64;
  const Image img = render_checkerboard(m, corners_of(m, 1, 1), o);
  const auto path = std::filesystem::temp_directory_path() / ("ricci_png_" + std::to_string(::getpid()) + ".png");
  write_png(path, img);
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(w, 96);
  EXPECT_EQ(h, 64);
  EXPECT_TRUE(std::equal(img.rgb.begin(), img.rgb.end(), data));
  stbi_image_free(data);
  std::filesystem::remove(path);
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(DomainSvg, ColoursFacesByDistortionAndMarksInvertedOnes) {
  // Two triangles of the unit square: K = 1 (white), K = 3 (red, above 2); then one inverted.
  const std::vector<Triangle> faces = {{0, 1, 2}, {0, 2, 3}};
  const SurfaceMesh mesh(4, faces);
  DomainPicture pic;
  pic.corner_uv = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 0), Vec2(1, 1), Vec2(0, 1)};
  pic.face_qc = {1.0, 3.0};
  const std::string svg = domain_svg(mesh, pic);
  EXPECT_EQ(count(svg, "<polygon"), 2);
  EXPECT_EQ(count(svg, "fill=\"#ffffff\"/>"), 1);
  EXPECT_EQ(count(svg, "fill=\"#ff0000\"/>"), 1);
  EXPECT_EQ(count(svg, "id=\"boundary\""), 1);
  EXPECT_EQ(count(svg, "id=\"seams\""), 0);  // one piece
  EXPECT_NE(svg.find(">0.2</text>"), std::string::npos);  // bar <= a quarter of width 1
  pic.corner_uv[4] = Vec2(-1, -1);  // face 1 now inverted, and the diagonal a seam
  const std::string bad = domain_svg(mesh, pic);
  EXPECT_EQ(count(bad, "fill=\"#000000\"/>"), 1);
  EXPECT_EQ(count(bad, "id=\"seams\""), 1);
  pic.face_qc = {1.0};
  EXPECT_THROW(domain_svg(mesh, pic), InvalidInput);
}

TEST(DomainSvg, DrawsCirclesAndPolygons) {
  const SurfaceMesh mesh(3, std::vector<Triangle>{{0, 1, 2}});
  DomainPicture pic;
  pic.corner_uv = {Vec2(0, 0), Vec2(0.5, 0), Vec2(0, 0.5)};
  pic.circles.push_back({Vec2::Zero(), 1.0});
  pic.polygons.push_back({Vec2(0, 0), Vec2(0.3, 0), Vec2(0, 0.3)});
  const std::string svg = domain_svg(mesh, pic);
  EXPECT_EQ(count(svg, "class=\"circle\""), 1);
  EXPECT_EQ(count(svg, "class=\"polygon\""), 1);
  EXPECT_EQ(count(svg, "id=\"legend\""), 0);  // no distortion given
  // As geodesics of the Poincare disk: a side between two points off a diameter is an arc, a
  // side along a diameter a segment.
  pic.geodesic_polygons = true;
  pic.polygons[0] = {Vec2(0.5, 0), Vec2(0, 0.5), Vec2(-0.5, 0)};
  const std::string arcs = domain_svg(mesh, pic);
  EXPECT_EQ(count(arcs, " 0 0 1 ") + count(arcs, " 0 0 0 "), 2);  // two arcs, one segment
}

}  // namespace
}  // namespace ricci
