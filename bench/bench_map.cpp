// Conformal maps of disks against CGAL: `ricci map --to disk` beside CGAL's Discrete Conformal Map
// (Discrete_conformal_map_parameterizer_3, circular border by arc length) and LSCM (free border),
// on the same meshes of about 20k to 1M faces: camelhead (22.7k, slivers) and face (34k) from
// ../shared/meshes, face subdivided once (137k) and hemisphere subdivided three and four times
// (256k, 1.02M).
//
// Each method runs as its own process on the same OFF file: `ricci map IN --to disk -o OUT.obj
// --report R.json` and `cgal_param --method dcm|lscm IN OUT.obj` (bench/cgal_param.cpp, the only
// program that includes CGAL; this file does not). Seconds are wall time of the whole process
// (reading, solving, writing), best of three runs below 100k faces and one run above; peak MB is
// the child's ru_maxrss. The UVs are then read back from each OUT.obj and measured here, with
// ricci::measure_distortion on the input triangles, so the three columns are measured alike:
// qc_mean (area-weighted mean of the dilatation K = s1 / s2), qc_max, and faces whose image is
// reversed. A method that fails (exit code, CGAL error, unreadable output) gets a failure row.
//
// Prints a Markdown table and writes the numbers to map_bench.json beside this program.
// `bench_map --max-faces N` skips larger cases, `--runs N` sets the runs of the small cases,
// `--keep` keeps the temporary folder (meshes, outputs, logs) and says where it is.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "bench_util.hpp"
#include "huge_pages.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "ricci/quality/distortion.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ricci;
using bench::ChildUsage;

struct Case {
  const char* name;  // also the file stem in the temporary folder
  const char* file;  // in ../shared/meshes
  int levels;        // midpoint subdivisions
};

const Case kCases[] = {
    {"camelhead", "camelhead.off", 0},         // 22.7k faces, 73 angles below 1 degree
    {"face", "face.obj", 0},                   // 34k
    {"face-sub1", "face.obj", 1},              // 137k
    {"hemisphere-sub3", "hemisphere.obj", 3},  // 256k
    {"hemisphere-sub4", "hemisphere.obj", 4},  // 1.02M
};
constexpr int kNumCases = static_cast<int>(std::size(kCases));

enum class Method { ricci, dcm, lscm };
const char* name(Method m) {
  return m == Method::ricci ? "ricci" : m == Method::dcm ? "CGAL DCM" : "CGAL LSCM";
}
const char* tag(Method m) {
  return m == Method::ricci ? "ricci" : m == Method::dcm ? "dcm" : "lscm";
}

template <std::size_t N>
void copy_text(char (&to)[N], std::string_view from) {
  const std::size_t n = std::min(from.size(), N - 1);
  std::memcpy(to, from.data(), n);
  to[n] = '\0';
}

// Written by the child that builds the meshes.
struct Prepared {
  int faces[kNumCases] = {};
  char error[kNumCases][160] = {};
};

Prepared prepare(const fs::path& shared, const fs::path& dir, long max_faces) {
  Prepared p;
  for (int i = 0; i < kNumCases; ++i) {
    try {
      const ReadResult in = read_mesh(shared / kCases[i].file);
      if (static_cast<long>(in.mesh.num_faces()) << (2 * kCases[i].levels) > max_faces) continue;
      const TriangleMesh mesh = subdivide_midpoint(in.mesh, kCases[i].levels);
      write_mesh(dir / (std::string(kCases[i].name) + ".off"), mesh);
      p.faces[i] = mesh.num_faces();
    } catch (const std::exception& e) {
      copy_text(p.error[i], e.what());
    }
  }
  return p;
}

struct Measured {
  bool ok = false;
  double qc_mean = 0, qc_max = 0;
  int flipped = 0, degenerate = 0;
  char error[200] = {};
};

Measured measure(const fs::path& input, const fs::path& output) {
  Measured m;
  try {
    const TriangleMesh mesh = read_mesh(input).mesh;
    const Distortion d = measure_distortion(mesh, read_corner_uvs(output, mesh));
    m.qc_mean = d.qc_mean;
    m.qc_max = d.qc_max;
    m.flipped = d.flipped_faces;
    m.degenerate = d.degenerate_faces;
    m.ok = true;
  } catch (const std::exception& e) {
    copy_text(m.error, e.what());
  }
  return m;
}

// The last non-empty line of a log, for a failure row.
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.size() > 120 ? last.substr(0, 117) + "..." : last;
}

// `key value` lines that cgal_param prints; 0 when absent.
double log_value(const fs::path& log, const std::string& key) {
  std::ifstream in(log);
  std::string k;
  double v = 0;
  while (in >> k)
    if (k == key && in >> v) return v;
  return 0;
}

struct Result {
  Method method = Method::ricci;
  bool ok = false;           // ran and produced UVs that were measured
  std::string status;        // "ok", "flipped_faces (exit 1)", or why it failed
  ChildUsage usage;          // of the fastest run
  double solve_seconds = 0;  // as the program itself reports (ricci: report `seconds`)
  Measured m;
  nlohmann::json report;  // ricci's --report
};

Result run_method(Method method, const fs::path& dir, const Case& c, int runs) {
  const std::string stem = std::string(c.name) + "." + tag(method);
  const fs::path in = dir / (std::string(c.name) + ".off");
  const fs::path out = dir / (stem + ".obj");
  const fs::path log = dir / (stem + ".log");
  const fs::path report = dir / (stem + ".json");
  std::vector<std::string> argv;
  if (method == Method::ricci) {
    argv = {RICCI_CLI_PATH, "map",        in.string(), "--to",         "disk",
            "-o",           out.string(), "--report",  report.string()};
  } else {
#ifdef RICCI_CGAL_PARAM_PATH
    argv = {RICCI_CGAL_PARAM_PATH, "--method", tag(method), in.string(), out.string()};
#endif
  }
  Result r;
  r.method = method;
  for (int run = 0; run < runs; ++run) {
    fs::remove(out);
    fs::remove(report);
    const ChildUsage u = bench::run_program(argv, log);
    bool usable = u.exited_ok();
    std::string status;
    nlohmann::json report_json;
    double solve_seconds = 0;
    if (method == Method::ricci) {
      // Exit 1 with status flipped_faces: converged, and the UVs were written; measure them.
      std::ifstream rf(report);
      report_json = nlohmann::json::parse(rf, nullptr, false);
      const std::string reported =
          report_json.is_object() ? report_json.value("status", std::string("?")) : "no report";
      solve_seconds = report_json.is_object() ? report_json.value("seconds", 0.0) : 0.0;
      if (!usable && reported == "flipped_faces" && fs::exists(out)) {
        usable = true;
        status = "flipped_faces (" + u.describe() + ")";
      } else if (!usable) {
        status = "failed: " + u.describe() + ", status " + reported + ": " + last_line(log);
      }
    } else {
      solve_seconds = log_value(log, "solve_seconds");
      if (!usable) status = "failed: " + u.describe() + ": " + last_line(log);
    }
    if (run == 0 || !usable || u.seconds < r.usage.seconds) {
      r.usage = u;
      r.status = status;
      r.report = std::move(report_json);
      r.solve_seconds = solve_seconds;
    }
    if (!usable) return r;
  }
  const std::optional<Measured> m = bench::run_in_child([&] { return measure(in, out); });
  if (!m || !m->ok) {
    r.status = "failed: output not measured: " + (m ? std::string(m->error) : "crashed");
    return r;
  }
  r.m = *m;
  r.ok = true;
  if (r.status.empty()) r.status = "ok";
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // The same allocator set-up as the `ricci` processes it times (and the peers it runs, which
  // inherit it): the floor and the peers get huge pages too.
  ricci::app::reexec_with_huge_pages(argv);
  long max_faces = 1100000;
  int small_runs = 3;
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--max-faces") == 0 && i + 1 < argc)
      max_faces = std::atol(argv[++i]);
    else if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      small_runs = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--keep") == 0)
      keep = true;
  }

  std::printf("Disk maps: ricci map --to disk against CGAL Surface_mesh_parameterization\n");
  const fs::path shared = bench::shared_meshes_dir();
  if (shared.empty()) {
    std::printf("skipped: ../shared/meshes not found at %s (set RICCI_SHARED_MESHES)\n",
                RICCI_SHARED_MESHES_DIR);
    return 0;
  }
  std::vector<Method> methods = {Method::ricci};
#ifdef RICCI_CGAL_PARAM_PATH
  methods.push_back(Method::dcm);
  methods.push_back(Method::lscm);
#else
  std::printf("skipped: CGAL not found (cgal_param not built): no DCM or LSCM rows, no ratio\n");
#endif

  const fs::path dir =
      fs::temp_directory_path() / ("ricci_bench_map_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The meshes are built in a child so that this process stays small: its peak RSS would
  // otherwise be carried into the children it measures (see bench_util.hpp).
  const std::optional<Prepared> prepared =
      bench::run_in_child([&] { return prepare(shared, dir, max_faces); });
  if (!prepared) {
    std::printf("failed: building the meshes crashed\n");
    return 1;
  }

  std::printf(
      "\n| mesh | faces | method | seconds | ratio to DCM | peak MB | qc_mean | qc_max | "
      "flipped | status |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---|\n");
  std::fflush(stdout);
  nlohmann::json json = nlohmann::json::array();
  for (int i = 0; i < kNumCases; ++i) {
    const Case& c = kCases[i];
    const int faces = prepared->faces[i];
    if (prepared->error[i][0]) {
      std::printf("| %s | | | | | | | | | failed: %s |\n", c.name, prepared->error[i]);
      continue;
    }
    if (faces == 0) continue;  // above --max-faces
    const int runs = faces < 100000 ? small_runs : 1;
    std::vector<Result> results;
    for (Method m : methods) results.push_back(run_method(m, dir, c, runs));
    double dcm_seconds = 0;
    for (const Result& r : results)
      if (r.method == Method::dcm && r.ok) dcm_seconds = r.usage.seconds;
    nlohmann::json jcase = {
        {"mesh", c.name}, {"source", c.file}, {"subdivisions", c.levels},
        {"faces", faces}, {"runs", runs},     {"methods", nlohmann::json::array()}};
    for (const Result& r : results) {
      if (!r.ok) {
        std::string why = r.status;  // a '|' would end the table cell
        std::replace(why.begin(), why.end(), '|', '/');
        std::printf("| %s | %d | %s | | | | | | | %s |\n", c.name, faces, name(r.method),
                    why.c_str());
      } else {
        char ratio[32] = "-";
        if (dcm_seconds > 0)
          std::snprintf(ratio, sizeof ratio, "%.2f", r.usage.seconds / dcm_seconds);
        std::printf("| %s | %d | %s | %.3f | %s | %.0f | %.4f | %.3f | %d | %s |\n", c.name, faces,
                    name(r.method), r.usage.seconds, ratio, r.usage.peak_mb, r.m.qc_mean,
                    r.m.qc_max, r.m.flipped, r.status.c_str());
      }
      nlohmann::json j = {{"method", tag(r.method)}, {"ok", r.ok}, {"status", r.status}};
      if (r.ok) {
        j["seconds"] = r.usage.seconds;
        j["solve_seconds"] = r.solve_seconds;
        j["ratio_to_dcm"] = dcm_seconds > 0 ? nlohmann::json(r.usage.seconds / dcm_seconds)
                                            : nlohmann::json(nullptr);
        j["peak_mb"] = r.usage.peak_mb;
        j["qc_mean"] = r.m.qc_mean;
        j["qc_max"] = r.m.qc_max;
        j["flipped_faces"] = r.m.flipped;
        j["degenerate_faces"] = r.m.degenerate;
      }
      if (r.method == Method::ricci && r.report.is_object()) j["ricci_report"] = r.report;
      jcase["methods"].push_back(j);
    }
    json.push_back(jcase);
    std::fflush(stdout);
  }

  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path out = (ec ? fs::path(argv[0]) : exe).parent_path() / "map_bench.json";
  std::ofstream(out) << json.dump(2) << '\n';
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  std::printf(
      "\nseconds: whole process (read, map, write OBJ), best of %d below 100k faces, else "
      "one run; peak MB: the child's ru_maxrss (bench_map's own %.0f MB is a floor under "
      "it); qc and flipped: measured here on each OBJ's UVs\nwrote %s\n",
      small_runs, static_cast<double>(self.ru_maxrss) / 1024.0, out.c_str());
  if (keep)
    std::printf("kept %s\n", dir.c_str());
  else
    fs::remove_all(dir);
  return 0;
}
