// Uniformization at scale, whole process: `ricci map IN --to auto -o OUT.obj --report R.json` on
// a disk (16k to 4.1M faces), a closed genus-0 surface (6.6k to 6.8M) and a closed genus-2 one
// (6.1k to 6.3M), shipped meshes refined by midpoint subdivision, each run as its own process so
// that its seconds and peak RSS (ru_maxrss) are the user's. The report gives the seconds per phase (read,
// validation, flow, layout, output), Newton steps, Cholesky factorizations, conjugate-gradient
// iterations and flips.
//
// The floor, timed in the same run (in a child of its own): one numeric Cholesky factorization
// plus one solve of the Hessian of the same system (vertex scaling at the input metric on the
// input triangulation: interior vertices free for the disk, every vertex but one for genus 0,
// every vertex in H2 for genus 2), after its symbolic analysis, best of two, with the solver the
// flow uses (CHOLMOD supernodal, the ordering its automatic choice takes: `ord`, nd for the nested
// dissection, amd for AMD). `ratio` is the whole process over the floor, `flow/floor` the flow
// phase alone. `amd f` is the same floor under AMD (the floor of sessions before the nested
// dissection), for comparison. The growth exponent of each family is the log-log slope of the whole
// process's seconds against faces from its smallest to its largest case.
//
// `bench_flow --max-faces N` skips larger cases, `--case K` runs case K only, `--keep DIR` keeps
// each case's input mesh there (caseK.obj), `--json PATH` writes the rows, the machine and the
// growth exponents (make bench: bench/results.json).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"
#include "blas_threads.hpp"
#include "huge_pages.hpp"
#include "ricci/flow/conformal_structure.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ricci;
using Clock = std::chrono::steady_clock;

struct Case {
  const char* family;
  const char* file;  // in tests/data
  int base_faces;
  int levels;
  Geometry geometry;
  bool closed;
};

const Case kCases[] = {
    {"disk", "hemisphere.obj", 4000, 1, Geometry::euclidean, false},       // 16k
    {"disk", "hemisphere.obj", 4000, 3, Geometry::euclidean, false},       // 256k
    {"disk", "hemisphere.obj", 4000, 4, Geometry::euclidean, false},       // 1.02M
    {"disk", "hemisphere.obj", 4000, 5, Geometry::euclidean, false},       // 4.1M
    {"genus 0", "spot_lowres.obj", 1654, 1, Geometry::euclidean, true},    // 6.6k
    {"genus 0", "spot_lowres.obj", 1654, 3, Geometry::euclidean, true},    // 106k
    {"genus 0", "spot_lowres.obj", 1654, 5, Geometry::euclidean, true},    // 1.69M
    {"genus 0", "spot_lowres.obj", 1654, 6, Geometry::euclidean, true},    // 6.8M
    {"genus 2", "double-torus.obj", 6144, 0, Geometry::hyperbolic, true},  // 6.1k
    {"genus 2", "double-torus.obj", 6144, 2, Geometry::hyperbolic, true},  // 98k
    {"genus 2", "double-torus.obj", 6144, 4, Geometry::hyperbolic, true},  // 1.57M
    {"genus 2", "double-torus.obj", 6144, 5, Geometry::hyperbolic, true},  // 6.3M
};

struct Prepared {
  int faces = 0;
  double floor_s = 0, analysis_s = 0, amd_floor_s = 0;
  int floor_threads = 0;    // the BLAS threads of the floor's best run (0: not OpenBLAS)
  bool dissection = false;  // the floor's ordering
  char error[160] = {};
};

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// In a child: the refined mesh written to `path`, and the floor.
Prepared prepare(const Case& c, const fs::path& path) {
  Prepared p;
  const TriangleMesh mesh = subdivide_midpoint(
      read_mesh(std::string(RICCI_BENCH_DATA_DIR) + "/" + c.file).mesh, c.levels);
  write_mesh(path, mesh);
  const SurfaceMesh sm(mesh);
  p.faces = sm.num_faces();
  const CurvatureTargets targets = c.geometry == Geometry::hyperbolic ? flat_targets(sm, false)
                                   : c.closed                         ? uniform_targets(sm)
                                                                      : flat_targets(sm, true);
  const EdgeData<double> lengths =
      initial_lengths(sm, edge_lengths(sm, mesh.positions), c.geometry, targets);
  const StructureInit init = make_conformal_structure(sm, lengths, c.geometry, Scheme::yamabe);
  const MetricState state = evaluate_metric(sm, init.structure, init.u);
  std::vector<int> row_of(static_cast<std::size_t>(sm.num_vertices()), -1);
  int n = 0;
  for (Vertex v : sm.vertices())
    if (!targets.fixed[v] && !(c.closed && c.geometry == Geometry::euclidean && v.idx == 0))
      row_of[static_cast<std::size_t>(v.idx)] = n++;
  HessianAssembler H(sm, row_of, n);
  H.fill(sm, state, c.geometry);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  // One numeric factorization plus one solve, best of two, after the analysis; under OpenBLAS
  // best of two with its default thread count and two with one thread (`ricci` sets one:
  // app/blas_threads.hpp), so that the floor is the faster of the two.
  const int default_threads = ricci::app::blas_threads();
  auto floor = [&](SparseCholesky& chol, int& threads_used) {
    double best = 1e300;
    std::vector<int> counts{default_threads};  // 0: another BLAS, left as it is
    if (default_threads > 1) counts.push_back(1);
    for (const int threads : counts) {
      if (threads > 0) ricci::app::set_blas_threads(threads);
      for (int rep = 0; rep < 2; ++rep) {
        const auto start = Clock::now();
        const bool ok = chol.factorize(H.lower());
        const Eigen::VectorXd x = chol.solve(b);
        const double s = seconds_since(start);
        if (s < best) best = s, threads_used = threads;
        if (!ok || !x.allFinite()) std::snprintf(p.error, sizeof p.error, "floor failed");
      }
    }
    if (default_threads > 0) ricci::app::set_blas_threads(default_threads);
    return best;
  };
  {
    SparseCholesky chol;
    const auto analysis_start = Clock::now();
    chol.analyze(H.lower());
    p.analysis_s = seconds_since(analysis_start);
    p.dissection = chol.ordering_used() == Ordering::nested_dissection;
    p.floor_s = floor(chol, p.floor_threads);
  }
  SparseCholesky amd(Ordering::amd);
  amd.analyze(H.lower());
  int amd_threads = 0;
  p.amd_floor_s = floor(amd, amd_threads);
  return p;
}

double phase(const nlohmann::json& r, const char* name) {
  return r.contains("phases_s") && r["phases_s"].contains(name) ? r["phases_s"][name].get<double>()
                                                                : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  // The same allocator set-up as the `ricci` processes it times (and the peers it runs, which
  // inherit it): the floor and the peers get huge pages too.
  ricci::app::reexec_with_huge_pages(argv);
  long max_faces = 8000000;
  std::string json_path;
  int only = -1;
  std::string keep;  // folder that keeps each case's input mesh
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--max-faces") == 0) max_faces = std::atol(argv[i + 1]);
    if (std::strcmp(argv[i], "--json") == 0) json_path = argv[i + 1];
    if (std::strcmp(argv[i], "--case") == 0) only = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--keep") == 0) keep = argv[i + 1];
  }
  const fs::path dir = fs::temp_directory_path() / ("ricci-bench-flow-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf(
      "ricci map --to auto, whole process, on refined meshes; floor: one Cholesky "
      "factorization + solve (%s)\n",
      SparseCholesky::backend());
  std::printf(
      "%-7s %-16s %8s %5s %4s %4s %7s %6s %6s %7s %7s %6s %7s %7s %3s %6s %6s %7s %5s  %s\n",
      "family", "mesh", "faces", "steps", "chol", "cg", "flips", "read", "valid", "flow", "layout",
      "output", "total", "floor", "ord", "ratio", "flow/f", "amd f", "B/f", "status");
  nlohmann::json rows = nlohmann::json::array();
  std::map<std::string, std::vector<std::pair<double, double>>> growth;  // family: (faces, s)
  for (int i = 0; i < static_cast<int>(std::size(kCases)); ++i) {
    const Case& c = kCases[i];
    if (only >= 0 ? i != only : static_cast<long>(c.base_faces) << (2 * c.levels) > max_faces)
      continue;
    const fs::path in = dir / "in.obj", out = dir / "out.obj", report = dir / "report.json";
    const std::optional<Prepared> prepared = bench::run_in_child([&] {
      Prepared p;
      try {
        p = prepare(c, in);
      } catch (const std::exception& e) {
        std::snprintf(p.error, sizeof p.error, "%s", e.what());
      }
      return p;
    });
    const Prepared p = prepared.value_or(Prepared{});
    std::string status = !prepared ? "prepare crashed" : p.error;
    nlohmann::json r;
    bench::ChildUsage usage;
    if (status.empty()) {
      usage = bench::run_program({RICCI_CLI_PATH, "map", in.string(), "--to", "auto", "-o",
                                  out.string(), "--report", report.string(), "--quiet"},
                                 dir / "log.txt");
      std::ifstream rs(report);
      if (rs) r = nlohmann::json::parse(rs, nullptr, false);
      status =
          r.is_object() && r.contains("status") ? r["status"].get<std::string>() : usage.describe();
      if (!usage.exited_ok()) status += " (" + usage.describe() + ")";
    }
    auto get = [&](const char* k) {
      return r.is_object() && r.contains(k) ? r[k].get<double>() : 0.0;
    };
    const double total = usage.seconds, flow = phase(r, "flow");
    const double ratio = p.floor_s > 0 ? total / p.floor_s : 0.0;
    const double flow_ratio = p.floor_s > 0 ? flow / p.floor_s : 0.0;
    const double bytes_per_face = p.faces ? usage.peak_mb * 1024.0 * 1024.0 / p.faces : 0.0;
    std::printf(
        "%-7s %-16s %8d %5.0f %4.0f %4.0f %7.0f %6.2f %6.2f %7.2f %7.2f %6.2f %7.2f %7.3f %3s "
        "%6.2f %6.2f %7.3f %5.0f  %s\n",
        c.family, c.file, p.faces, get("newton_iterations"), get("factorizations"),
        get("cg_iterations"), get("flips"), phase(r, "read"), phase(r, "validation"), flow,
        phase(r, "layout"), phase(r, "output"), total, p.floor_s, p.dissection ? "nd" : "amd",
        ratio, flow_ratio, p.amd_floor_s, bytes_per_face, status.c_str());
    std::fflush(stdout);
    rows.push_back(
        {{"family", c.family},
         {"mesh", c.file},
         {"levels", c.levels},
         {"faces", p.faces},
         {"newton_steps", get("newton_iterations")},
         {"factorizations", get("factorizations")},
         {"cg_iterations", get("cg_iterations")},
         {"flips", get("flips")},
         {"phases_s", r.is_object() && r.contains("phases_s") ? r["phases_s"] : nlohmann::json()},
         {"total_s", total},
         {"floor_s", p.floor_s},
         {"floor_analysis_s", p.analysis_s},
         {"floor_ordering", p.dissection ? "nested_dissection" : "amd"},
         {"floor_blas_threads", p.floor_threads},
         {"amd_floor_s", p.amd_floor_s},
         {"ratio_to_amd_floor", p.amd_floor_s > 0 ? total / p.amd_floor_s : 0.0},
         {"ratio_to_floor", ratio},
         {"flow_ratio_to_floor", flow_ratio},
         {"peak_bytes_per_face", bytes_per_face},
         {"status", status}});
    if (p.faces > 0 && total > 0 && usage.exited_ok())
      growth[c.family].emplace_back(p.faces, total);
    std::error_code ec;
    if (!keep.empty())
      fs::copy_file(in, fs::path(keep) / ("case" + std::to_string(i) + ".obj"),
                    fs::copy_options::overwrite_existing, ec);
    fs::remove(in, ec);
    fs::remove(out, ec);
    fs::remove(report, ec);
  }
  fs::remove_all(dir);
  nlohmann::json exponents = nlohmann::json::object();
  for (const auto& [family, points] : growth) {
    if (points.size() < 2) continue;
    const auto& [f0, s0] = points.front();
    const auto& [f1, s1] = points.back();
    const double e = std::log(s1 / s0) / std::log(f1 / f0);
    exponents[family] = e;
    std::printf("growth exponent (%s, %.0f to %.0f faces): time ~ faces^%.2f\n", family.c_str(), f0,
                f1, e);
  }
  if (!json_path.empty()) {
    std::string cpu;
    std::ifstream info("/proc/cpuinfo");
    for (std::string line; std::getline(info, line);)
      if (line.rfind("model name", 0) == 0) {
        cpu = line.substr(line.find(':') + 2);
        break;
      }
    const nlohmann::json doc = {
        {"benchmark", "bench_flow"},
        {"machine", {{"cpu", cpu}, {"threads", std::thread::hardware_concurrency()}}},
        {"backend", SparseCholesky::backend()},
        {"rows", rows},
        {"growth_exponent", exponents}};
    std::ofstream(json_path) << doc.dump(2) << "\n";
    std::printf("wrote %s\n", json_path.c_str());
  }
  return 0;
}
