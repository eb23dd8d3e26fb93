// libFuzzer target for the flows and maps behind `ricci map` (app::compute_map): small meshes
// made from the input bytes (fuzz_meshes.hpp), every target. Each run must refuse with a
// ricci::Error naming the defect, or return; a returned map has finite image points and a report
// without NaN or infinity. Anything else (another exception, a crash, a sanitizer report, a hang
// beyond libFuzzer's -timeout) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "fuzz_meshes.hpp"
#include "map_job.hpp"
#include "ricci/error.hpp"

namespace {

void check_finite(const nlohmann::json& j) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) std::abort();
  if (j.is_array() || j.is_object())
    for (const auto& x : j) check_finite(x);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ricci::fuzz::Bytes in{data, size};
  static const char* const targets[] = {"auto",       "disk",          "rectangle",
                                        "annulus",    "sphere",        "torus",
                                        "hyperbolic", "circle-domain", "free-boundary"};
  const char* to = targets[in.next(9)];
  const int flags = in.next(256);
  const ricci::TriangleMesh mesh = ricci::fuzz::make_mesh(in, flags);
  ricci::app::MapArgs args;
  args.to = to;
  args.max_iter = 30;
  args.no_flips = flags & 8;
  args.silent = true;
  try {
    const ricci::app::MapOutcome out = ricci::app::compute_map(mesh, args);
    for (const ricci::Vec2& z : out.map.corner_uv)
      if (!std::isfinite(z.x()) || !std::isfinite(z.y())) std::abort();
    check_finite(out.report);
  } catch (const ricci::Error&) {
  }
  return 0;
}
