#include "ricci/render/domain_svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "ricci/error.hpp"
#include "ricci/geometry/planar.hpp"

namespace ricci {

namespace {

std::string colour_of(double qc, double red_qc) {
  if (!std::isfinite(qc)) return "#999999";
  const double t = std::clamp(std::log(std::max(qc, 1.0)) / std::log(red_qc), 0.0, 1.0);
  // white -> yellow (t = 1/2) -> red
  const int g = static_cast<int>(std::lround(255 * std::min(1.0, 2 - 2 * t)));
  const int b = static_cast<int>(std::lround(255 * std::max(0.0, 1 - 2 * t)));
  return fmt::format("#ff{:02x}{:02x}", g, b);
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string domain_svg(const SurfaceMesh& mesh, const DomainPicture& pic, const SvgOptions& options) {
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  if (pic.corner_uv.size() != 3 * nf)
    throw InvalidInput(fmt::format("domain_svg: {} image corners for {} faces", pic.corner_uv.size(), nf));
  if (!pic.face_qc.empty() && pic.face_qc.size() != nf)
    throw InvalidInput(fmt::format("domain_svg: {} distortion values for {} faces", pic.face_qc.size(), nf));
  if (!(options.red_qc > 1) || !std::isfinite(options.red_qc))
    throw InvalidInput(fmt::format("domain_svg: red_qc must be a number above 1, not {}", options.red_qc));
  if (options.size < 16 || options.size > 100000)
    throw InvalidInput(fmt::format("domain_svg: size {} outside [16, 100000]", options.size));
  for (std::size_t k = 0; k < pic.circles.size(); ++k)
    if (!pic.circles[k].centre.allFinite() || !std::isfinite(pic.circles[k].radius) || !(pic.circles[k].radius >= 0))
      throw InvalidInput(fmt::format("domain_svg: circle {} has a non-finite centre or radius", k));
  for (std::size_t k = 0; k < pic.polygons.size(); ++k)
    for (const Vec2& p : pic.polygons[k])
      if (!p.allFinite()) throw InvalidInput(fmt::format("domain_svg: polygon {} has a non-finite corner", k));
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t c = 0; c < pic.corner_uv.size(); ++c) {
    const Vec2& p = pic.corner_uv[c];
    if (!p.allFinite())
      throw InvalidInput(fmt::format("domain_svg: face {} has a non-finite image point", c / 3));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const SvgCircle& c : pic.circles) {
    lo = lo.cwiseMin(c.centre - Vec2::Constant(c.radius));
    hi = hi.cwiseMax(c.centre + Vec2::Constant(c.radius));
  }
  if (nf == 0) lo = hi = Vec2::Zero();
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-300});
  const double margin = 0.05 * extent;
  const double legend = 60;  // pixels below the domain for the scale bar and the colour legend
  const double scale = (options.size - 2.0) / (extent + 2 * margin);
  const double width = (hi.x() - lo.x() + 2 * margin) * scale;
  const double height = (hi.y() - lo.y() + 2 * margin) * scale;
  auto X = [&](const Vec2& p) { return (p.x() - lo.x() + margin) * scale; };
  auto Y = [&](const Vec2& p) { return (hi.y() - p.y() + margin) * scale; };
  const double stroke = std::max(0.15, std::min(1.0, 0.3 * std::sqrt(width * height / std::max<double>(1, static_cast<double>(nf)))));

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 "
      "{:.2f} {:.2f}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      std::ceil(width), std::ceil(height + legend), width, height + legend);
  if (!pic.title.empty())
    svg += fmt::format("<title>{}</title>\n", escape(pic.title));
  // Faces, coloured by K (inverted ones black).
  svg += fmt::format("<g id=\"faces\" stroke=\"{}\" stroke-width=\"{:.3f}\" stroke-linejoin=\"round\">\n",
                     options.edges ? "#5a6a8a" : "none", stroke);
  for (std::size_t f = 0; f < nf; ++f) {
    const Vec2 &a = pic.corner_uv[3 * f], &b = pic.corner_uv[3 * f + 1], &c = pic.corner_uv[3 * f + 2];
    const double area2 = signed_area2(a, b, c);
    const std::string fill = area2 <= 0 ? "#000000"
                             : pic.face_qc.empty() ? "#ffffff"
                                                   : colour_of(pic.face_qc[f], options.red_qc);
    svg += fmt::format("<polygon points=\"{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}\" fill=\"{}\"/>\n",
                       X(a), Y(a), X(b), Y(b), X(c), Y(c), fill);
  }
  svg += "</g>\n";
  // Boundary and seams: an edge is a seam when its two faces place one of its ends differently.
  std::string boundary, seams;
  auto corner_of = [&](Face f, Vertex v) -> const Vec2& {
    const auto vs = mesh.face_vertices(f);
    const std::size_t k = vs[0] == v ? 0 : vs[1] == v ? 1 : 2;
    return pic.corner_uv[3 * static_cast<std::size_t>(f.idx) + k];
  };
  for (Edge e : mesh.edges()) {
    Halfedge h = SurfaceMesh::halfedge(e);
    if (mesh.is_boundary(h)) h = SurfaceMesh::twin(h);
    const Vertex a = mesh.tail(h), b = mesh.tip(h);
    const Vec2 &pa = corner_of(mesh.face(h), a), &pb = corner_of(mesh.face(h), b);
    const std::string line = fmt::format("M{:.2f},{:.2f}L{:.2f},{:.2f}", X(pa), Y(pa), X(pb), Y(pb));
    if (mesh.is_boundary(e)) {
      boundary += line;
      continue;
    }
    const Face g = mesh.face(SurfaceMesh::twin(h));
    const double tol = 1e-9 * extent;
    if ((corner_of(g, a) - pa).norm() > tol || (corner_of(g, b) - pb).norm() > tol) {
      seams += line;
      const Vec2 &qa = corner_of(g, a), &qb = corner_of(g, b);
      seams += fmt::format("M{:.2f},{:.2f}L{:.2f},{:.2f}", X(qa), Y(qa), X(qb), Y(qb));
    }
  }
  const double thick = std::max(1.0, 4 * stroke);
  if (!seams.empty())
    svg += fmt::format("<path id=\"seams\" d=\"{}\" fill=\"none\" stroke=\"#1f9e3a\" stroke-width=\"{:.2f}\"/>\n", seams, thick);
  if (!boundary.empty())
    svg += fmt::format("<path id=\"boundary\" d=\"{}\" fill=\"none\" stroke=\"#111111\" stroke-width=\"{:.2f}\"/>\n", boundary, thick);
  for (const SvgCircle& c : pic.circles)
    svg += fmt::format("<circle class=\"circle\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"none\" stroke=\"#1565c0\" stroke-width=\"{:.2f}\" stroke-dasharray=\"6,4\"/>\n",
                       X(c.centre), Y(c.centre), c.radius * scale, thick / 2);
  for (const auto& poly : pic.polygons) {
    if (poly.empty()) continue;
    std::string d = fmt::format("M{:.2f},{:.2f}", X(poly[0]), Y(poly[0]));
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec2 &p = poly[k], &q = poly[(k + 1) % poly.size()];
      const double cr = p.x() * q.y() - p.y() * q.x();
      if (!pic.geodesic_polygons || std::abs(cr) < 1e-12 || p.squaredNorm() < 1e-24) {
        d += fmt::format("L{:.2f},{:.2f}", X(q), Y(q));
        continue;
      }
      // The circle through p, q and the inversion p / |p|^2 of p is orthogonal to the unit
      // circle: its arc between p and q inside the disk is the geodesic.
      const Vec2 r = p / p.squaredNorm();
      const double ax = p.x(), ay = p.y(), bx = q.x(), by = q.y(), cx = r.x(), cy = r.y();
      const double den = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
      if (std::abs(den) < 1e-300) {
        d += fmt::format("L{:.2f},{:.2f}", X(q), Y(q));
        continue;
      }
      const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
      const Vec2 centre((a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / den,
                        (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / den);
      const double radius = (p - centre).norm();
      const Vec2 u = p - centre, w = q - centre;
      // SVG's sweep flag 1 turns in the page's positive angle direction, which (y down) is the
      // plane's clockwise: a counterclockwise turn about the centre is sweep 0.
      const int sweep = u.x() * w.y() - u.y() * w.x() > 0 ? 0 : 1;
      d += fmt::format("A{:.2f},{:.2f} 0 0 {} {:.2f},{:.2f}", radius * scale, radius * scale, sweep, X(q), Y(q));
    }
    svg += fmt::format("<path class=\"polygon\" d=\"{}Z\" fill=\"none\" stroke=\"#c62828\" stroke-width=\"{:.2f}\"/>\n", d, thick / 2);
  }
  // Scale bar: 1, 2 or 5 times a power of ten, at most a quarter of the domain's width.
  const double quarter = std::max(hi.x() - lo.x(), 1e-300) / 4;
  const double p10 = std::pow(10.0, std::floor(std::log10(quarter)));
  double bar = p10;
  for (double m : {2.0, 5.0})
    if (m * p10 <= quarter) bar = m * p10;
  const double y0 = height + 20;
  svg += fmt::format(
      "<g id=\"scale\"><line x1=\"10\" y1=\"{0:.1f}\" x2=\"{1:.1f}\" y2=\"{0:.1f}\" stroke=\"black\" stroke-width=\"3\"/>"
      "<text x=\"10\" y=\"{2:.1f}\" font-family=\"sans-serif\" font-size=\"13\">{3:g}</text></g>\n",
      y0, 10 + bar * scale, y0 + 18, bar);
  // Colour legend for K.
  if (!pic.face_qc.empty()) {
    const double x0 = std::max(10 + bar * scale + 40, width - 230);
    svg += "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"13\">";
    for (int i = 0; i < 10; ++i) {
      const double qc = std::pow(options.red_qc, i / 9.0);
      svg += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"15\" height=\"12\" fill=\"{}\" stroke=\"#888\" stroke-width=\"0.5\"/>",
                         x0 + 15 * i, y0 - 10, colour_of(qc, options.red_qc));
    }
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">K = 1</text><text x=\"{:.1f}\" y=\"{:.1f}\">{:g}+</text></g>\n",
                       x0, y0 + 18, x0 + 120, y0 + 18, options.red_qc);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace ricci
