// Closed surfaces: `ricci map MESH --to auto` (sphere, flat torus, hyperbolic) on real meshes of
// ../shared/meshes and on subdivisions of them, each as its own process: wall seconds of the
// whole process, peak MB (ru_maxrss) and KB per face, Newton steps, flips, the status and the
// target's invariant; then, per surface with several sizes, the growth exponent of time against
// faces (least squares on log-log). One run each.
//
// Prints a Markdown table. `bench_closed --max-faces N` skips larger cases.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ricci;

struct Case {
  const char* surface;  // series name for the growth exponent
  const char* file;     // in ../shared/meshes
  int levels;           // midpoint subdivisions
};

const Case kCases[] = {
    {"spot (sphere)", "spot_lowres.obj", 0},    {"spot (sphere)", "spot_lowres.obj", 2},
    {"spot (sphere)", "spot_lowres.obj", 4},    {"kitten (torus)", "kitten.obj", 0},
    {"kitten (torus)", "kitten.obj", 1},        {"double torus", "double-torus.obj", 0},
    {"double torus", "double-torus.obj", 1},    {"double torus", "double-torus.obj", 2},
    {"double torus", "double-torus.obj", 3},    {"botijo (genus 5)", "botijo.off", 0},
};

std::string invariant(const nlohmann::json& r) {
  char buf[160] = "";
  if (r.contains("tau_reduced"))
    std::snprintf(buf, sizeof buf, "tau_reduced %.6f%+.6fi", r["tau_reduced"][0].get<double>(),
                  r["tau_reduced"][1].get<double>());
  else if (r.contains("relation_error"))
    std::snprintf(buf, sizeof buf, "relation %.1e, systole %.5f", r["relation_error"].get<double>(),
                  r.value("systole", 0.0));
  else if (r.contains("centroid")) {
    double n = 0;
    for (const auto& c : r["centroid"]) n += c.get<double>() * c.get<double>();
    std::snprintf(buf, sizeof buf, "centroid %.1e", std::sqrt(n));
  }
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  long max_faces = 2000000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--max-faces") == 0) max_faces = std::atol(argv[i + 1]);
  const fs::path shared = bench::shared_meshes_dir();
  if (shared.empty()) {
    std::printf("bench_closed: ../shared/meshes not found, skipped\n");
    return 0;
  }
  const fs::path dir = fs::temp_directory_path() / ("ricci_bench_closed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::printf("Closed surfaces: ricci map --to auto, whole process, one run each\n\n");
  std::printf("| surface | faces | target | status | s | peak MB | KB/face | Newton | flips | invariant |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::map<std::string, std::vector<std::pair<double, double>>> series;  // faces, seconds
  for (const Case& c : kCases) {
    TriangleMesh mesh;
    try {
      mesh = read_mesh(shared / c.file).mesh;
      if (static_cast<long>(mesh.num_faces()) << (2 * c.levels) > max_faces) continue;
      mesh = subdivide_midpoint(mesh, c.levels);
    } catch (const std::exception& e) {
      std::printf("| %s | - | - | cannot prepare: %s | | | | | | |\n", c.surface, e.what());
      continue;
    }
    const std::string stem = std::string(c.file) + ".sub" + std::to_string(c.levels);
    const fs::path in = dir / (stem + ".ply"), report = dir / (stem + ".json"), log = dir / (stem + ".log");
    write_mesh(in, mesh);
    const bench::ChildUsage u =
        bench::run_program({RICCI_CLI_PATH, "map", in.string(), "--report", report.string()}, log);
    std::ifstream rf(report);
    const nlohmann::json r = nlohmann::json::parse(rf, nullptr, false);
    const std::string status = r.is_object() ? r.value("status", std::string("?")) : "no report (" + u.describe() + ")";
    const double faces = static_cast<double>(mesh.num_faces());
    std::printf("| %s | %d | %s | %s | %.2f | %.0f | %.2f | %d | %d | %s |\n", c.surface, mesh.num_faces(),
                r.is_object() ? r.value("target", std::string("?")).c_str() : "?", status.c_str(), u.seconds,
                u.peak_mb, u.peak_mb * 1024.0 / faces, r.is_object() ? r.value("newton_iterations", 0) : 0,
                r.is_object() ? r.value("flips", 0) : 0, r.is_object() ? invariant(r).c_str() : "");
    std::fflush(stdout);
    if (u.exited_ok()) series[c.surface].emplace_back(faces, u.seconds);
  }
  std::printf("\nGrowth of time with faces (least squares of log s on log faces):\n");
  for (const auto& [surface, points] : series) {
    if (points.size() < 2) continue;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [f, s] : points) {
      const double x = std::log(f), y = std::log(s);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double n = static_cast<double>(points.size());
    std::printf("  %s: seconds ~ faces^%.2f over %zu sizes\n", surface.c_str(),
                (n * sxy - sx * sy) / (n * sxx - sx * sx), points.size());
  }
  fs::remove_all(dir);
  return 0;
}
