// A picture of a map's domain as SVG: the image faces coloured by their quasi-conformal
// dilatation K (DESIGN.md section 5), the mesh edges, the boundary, the seams where the domain
// was cut (edges whose two faces disagree on the image of their ends), optional circles (round
// holes, the unit circle of the disk models) and polygons (the canonical 4g-gon), a scale bar and
// a colour legend.
//
// Colour of K: t = min(1, log K / log K_red), K_red = 2 by default, blended from white (t = 0)
// through yellow to red (t = 1); faces with infinite K (degenerate) are grey, inverted ones black.
// The domain is fitted into the picture (y up); the scale bar has the largest length 1, 2 or 5
// times a power of ten not above a quarter of the domain's width.
#pragma once

#include <string>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct SvgCircle {
  Vec2 centre = Vec2::Zero();
  double radius = 1;
};

struct DomainPicture {
  std::vector<Vec2> corner_uv;   // 3 per face, in face order
  std::vector<double> face_qc;   // K per face (empty: no colouring)
  std::vector<SvgCircle> circles;
  std::vector<std::vector<Vec2>> polygons;  // closed
  // Draw the polygons' sides as hyperbolic geodesics of the Poincare disk (arcs of circles
  // orthogonal to the unit circle, through both corners) instead of straight segments.
  bool geodesic_polygons = false;
  std::string title;
};

struct SvgOptions {
  int size = 800;          // pixels of the longer side
  double red_qc = 2.0;     // K drawn full red
  bool edges = true;       // draw the mesh edges (off for very large meshes: faces only)
};

// Precondition: corner_uv has 3 entries per face of mesh, face_qc none or one per face. Throws
// InvalidInput otherwise, for a non-finite coordinate (naming the face, circle or polygon), a
// red_qc not above 1 or a size outside [16, 100000].
std::string domain_svg(const SurfaceMesh& mesh, const DomainPicture& picture,
                       const SvgOptions& options = {});

}  // namespace ricci
