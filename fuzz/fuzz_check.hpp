// The property every reader's fuzz target checks.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::fuzz {

// Reads the input; a mesh that comes back must have faces, in-range indices and finite
// positions, and manifold_mesh (the front ends' check) must accept it exactly when the full
// validation does. IOError is the expected way to refuse; any other exception escapes and
// libFuzzer reports it.
template <typename Reader>
int check(const std::uint8_t* data, std::size_t size, Reader reader) {
  const std::span<const char> bytes(reinterpret_cast<const char*>(data), size);
  try {
    const ReadResult result = reader(bytes, "fuzz");
    const TriangleMesh& mesh = result.mesh;
    if (mesh.triangles.empty()) std::abort();
    for (const Triangle& t : mesh.triangles) {
      for (const int v : t) {
        if (v < 0 || v >= mesh.num_vertices()) std::abort();
      }
    }
    for (const Vec3& p : mesh.positions) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) std::abort();
    }
    const bool valid = validate_mesh(mesh).is_oriented_manifold();
    bool built = true;
    try {
      manifold_mesh(mesh, "fuzz");
    } catch (const TopologyError&) {
      built = false;
    }
    if (built != valid) std::abort();
  } catch (const IOError&) {
  }
  return 0;
}

}  // namespace ricci::fuzz
