#include "ricci/render/checkerboard.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

namespace ricci {

Image render_checkerboard(const TriangleMesh& mesh, const std::vector<Vec2>& corner_uv,
                          const CheckerOptions& o) {
  const std::size_t nf = mesh.triangles.size();
  if (corner_uv.size() != 3 * nf)
    throw InvalidInput(fmt::format("render_checkerboard: {} image corners for {} faces", corner_uv.size(), nf));
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw InvalidInput(fmt::format("render_checkerboard: image size {} x {} outside [16, 8192]", o.width, o.height));
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (!mesh.positions[v].allFinite())
      throw InvalidInput(fmt::format("render_checkerboard: vertex {} has a non-finite position", v));
  for (std::size_t f = 0; f < nf; ++f)
    for (int v : mesh.triangles[f])
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.positions.size())
        throw InvalidInput(fmt::format("render_checkerboard: face {} refers to vertex {} of {}", f, v,
                                       mesh.positions.size()));
  for (std::size_t c = 0; c < corner_uv.size(); ++c)
    if (!corner_uv[c].allFinite())
      throw InvalidInput(fmt::format("render_checkerboard: face {} has a non-finite image point", c / 3));
  Image img;
  img.width = o.width;
  img.height = o.height;
  img.rgb.resize(3 * static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height));
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    std::copy(o.background.begin(), o.background.end(), img.rgb.begin() + static_cast<std::ptrdiff_t>(i));
  if (nf == 0) return img;

  // Camera frame: d towards the viewer, (r, s) the image axes.
  std::vector<char> used(mesh.positions.size(), 0);
  for (const Triangle& t : mesh.triangles)
    for (int v : t) used[static_cast<std::size_t>(v)] = 1;
  Vec3 mean = Vec3::Zero();
  double count = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (used[v]) {
      mean += mesh.positions[v];
      ++count;
    }
  mean /= count;
  Vec3 d;
  if (o.view && o.view->norm() > 0) {
    d = o.view->normalized();
  } else {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      if (used[v]) {
        const Vec3 q = mesh.positions[v] - mean;
        cov += q * q.transpose();
      }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    d = eig.eigenvectors().col(0);  // least spread
  }
  const Vec3 helper = std::abs(d.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
  const Vec3 r = helper.cross(d).normalized(), s = d.cross(r);
  // Fit into the image with a 5% margin.
  double lo_r = std::numeric_limits<double>::infinity(), hi_r = -lo_r, lo_s = lo_r, hi_s = -lo_r;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (used[v]) {
      const Vec3 q = mesh.positions[v] - mean;
      lo_r = std::min(lo_r, q.dot(r));
      hi_r = std::max(hi_r, q.dot(r));
      lo_s = std::min(lo_s, q.dot(s));
      hi_s = std::max(hi_s, q.dot(s));
    }
  const double span = std::max({(hi_r - lo_r) / o.width, (hi_s - lo_s) / o.height, 1e-300}) * 1.1;
  const double cr = (lo_r + hi_r) / 2, cs = (lo_s + hi_s) / 2;
  auto screen = [&](const Vec3& p, double& x, double& y, double& depth) {
    const Vec3 q = p - mean;
    x = (q.dot(r) - cr) / span + o.width / 2.0;
    y = o.height / 2.0 - (q.dot(s) - cs) / span;
    depth = q.dot(d);  // larger is nearer
  };
  // Check size from the image points' extent.
  Vec2 ulo = corner_uv[0], uhi = corner_uv[0];
  for (const Vec2& p : corner_uv) {
    ulo = ulo.cwiseMin(p);
    uhi = uhi.cwiseMax(p);
  }
  const double check = std::max((uhi - ulo).maxCoeff(), 1e-300) / std::max(1, o.checks_across);
  // Check coordinates: (u - ulo) / check, or lattice coordinates times the counts.
  Eigen::Matrix2d to_checks = Eigen::Matrix2d::Identity() / check;
  Vec2 origin = ulo;
  if (o.lattice) {
    const Vec2 w1 = (*o.lattice)[0], w2 = (*o.lattice)[1];
    Eigen::Matrix2d W;
    W << w1.x(), w2.x(), w1.y(), w2.y();
    const double det = W.determinant();
    if (!(std::abs(det) > 0) || !std::isfinite(det))
      throw InvalidInput("render_checkerboard: the lattice's periods are parallel");
    const double h = std::abs(det) / w1.norm();
    const double n1 = std::max(1, o.checks_across);
    const double n2 = std::max(1.0, std::round(n1 * h / w1.norm()));
    to_checks = Eigen::Vector2d(n1, n2).asDiagonal() * W.inverse();
    origin = Vec2::Zero();
  }

  std::vector<double> zbuf(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height),
                           -std::numeric_limits<double>::infinity());
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 &p0 = mesh.positions[static_cast<std::size_t>(t[0])], &p1 = mesh.positions[static_cast<std::size_t>(t[1])],
               &p2 = mesh.positions[static_cast<std::size_t>(t[2])];
    const Vec3 n = (p1 - p0).cross(p2 - p0);
    const double nn = n.norm();
    if (!(nn > 0)) continue;
    const double shade = 0.25 + 0.75 * std::abs(n.dot(d)) / nn;
    double x[3], y[3], z[3];
    screen(p0, x[0], y[0], z[0]);
    screen(p1, x[1], y[1], z[1]);
    screen(p2, x[2], y[2], z[2]);
    const double area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (area == 0) continue;
    const int x_lo = std::max(0, static_cast<int>(std::floor(std::min({x[0], x[1], x[2]}))));
    const int x_hi = std::min(o.width - 1, static_cast<int>(std::ceil(std::max({x[0], x[1], x[2]}))));
    const int y_lo = std::max(0, static_cast<int>(std::floor(std::min({y[0], y[1], y[2]}))));
    const int y_hi = std::min(o.height - 1, static_cast<int>(std::ceil(std::max({y[0], y[1], y[2]}))));
    for (int py = y_lo; py <= y_hi; ++py)
      for (int px = x_lo; px <= x_hi; ++px) {
        const double qx = px + 0.5, qy = py + 0.5;
        // Barycentric coordinates of the pixel centre.
        const double b0 = ((x[1] - qx) * (y[2] - qy) - (x[2] - qx) * (y[1] - qy)) / area;
        const double b1 = ((x[2] - qx) * (y[0] - qy) - (x[0] - qx) * (y[2] - qy)) / area;
        const double b2 = 1 - b0 - b1;
        if (b0 < 0 || b1 < 0 || b2 < 0) continue;
        const double depth = b0 * z[0] + b1 * z[1] + b2 * z[2];
        const std::size_t pix = static_cast<std::size_t>(py) * static_cast<std::size_t>(o.width) + static_cast<std::size_t>(px);
        if (depth <= zbuf[pix]) continue;
        zbuf[pix] = depth;
        const Vec2 uv = b0 * corner_uv[3 * f] + b1 * corner_uv[3 * f + 1] + b2 * corner_uv[3 * f + 2];
        const Vec2 q = to_checks * (uv - origin);
        const long long cu = static_cast<long long>(std::floor(q.x()));
        const long long cv = static_cast<long long>(std::floor(q.y()));
        const auto& colour = ((cu + cv) % 2 == 0) ? o.dark : o.light;
        for (int k = 0; k < 3; ++k)
          img.rgb[3 * pix + static_cast<std::size_t>(k)] =
              static_cast<std::uint8_t>(std::lround(colour[static_cast<std::size_t>(k)] * shade));
      }
  }
  return img;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    throw InvalidInput(fmt::format("write_png: {}: an image of {} x {} with {} bytes", path.string(),
                                   image.width, image.height, image.rgb.size()));
  std::string bytes;
  auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(), 3 * image.width))
    throw IOError(fmt::format("{}: cannot encode the PNG", path.string()));
  write_file_atomically(path, bytes);
}

}  // namespace ricci
