// `ricci batch DIR --out DIR2`: `ricci map` over every mesh of a folder, in parallel, past
// failures, with per-mesh outputs and one summary.csv.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "map_run.hpp"
#include "output.hpp"
#include "ricci/error.hpp"

namespace ricci::cli {

namespace {

struct BatchArgs {
  std::string dir, out, to = "auto";
  int jobs = 1, checks = 16;
  bool no_pictures = false, quiet = false;
};

struct Row {
  std::string mesh, topology, target, status, invariants, message;
  int exit_code = 0;
  double qc_mean = 0, qc_max = 0, seconds = 0;
  long long flipped = -1;
};

std::string csv(const std::string& field) {
  if (field.find_first_of(",\"\n") == std::string::npos) return field;
  std::string q = "\"";
  for (char c : field) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The invariants of a report in one short field.
std::string invariants_of(const nlohmann::json& j) {
  std::vector<std::string> parts;
  auto num = [&](const char* key, const char* name) {
    if (j.contains(key) && j[key].is_number()) parts.push_back(fmt::format("{}={:.10g}", name, j[key].get<double>()));
  };
  auto complex = [&](const char* key, const char* name) {
    if (j.contains(key) && j[key].is_array() && j[key].size() == 2)
      parts.push_back(fmt::format("{}={:.8g}{:+.8g}i", name, j[key][0].get<double>(), j[key][1].get<double>()));
  };
  num("modulus", "modulus");
  num("inner_radius", "inner_radius");
  complex("tau_reduced", "tau_reduced");
  num("relation_error", "relation_error");
  num("hyperbolic_area", "area");
  num("systole", "systole");
  num("boundary_length", "boundary_length");
  if (j.contains("auto_fallback"))
    parts.push_back(j["auto_fallback"].value("used", false) ? "free_boundary_fallback=used"
                                                            : "free_boundary_fallback=not_used");
  if (j.contains("circles")) parts.push_back(fmt::format("circles={}", j["circles"].size()));
  if (j.contains("centroid") && j["centroid"].is_array()) {
    double n = 0;
    for (const auto& c : j["centroid"]) n += c.get<double>() * c.get<double>();
    parts.push_back(fmt::format("centroid={:.3g}", std::sqrt(n)));
  }
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : " ") + p;
  return s;
}

bool is_mesh(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".obj" || e == ".off" || e == ".ply" || e == ".stl";
}

}  // namespace

Action add_batch(CLI::App& app) {
  auto a = std::make_shared<BatchArgs>();
  app.add_option("DIR", a->dir, "Folder of meshes (.obj .off .ply .stl; not recursive)")->required();
  app.add_option("--out", a->out, "Output folder: one subfolder per mesh and summary.csv")->required();
  app.add_option("--to", a->to, "Target as for ricci map (default auto: from each topology)");
  app.add_option("--jobs", a->jobs, "Meshes mapped at once (default 1)")->check(CLI::Range(1, 256));
  app.add_option("--checks", a->checks, "Checks across the domain in the PNG (default 16)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--no-pictures", a->no_pictures, "No SVG and PNG per mesh");
  app.add_flag("--quiet", a->quiet, "No line per finished mesh on stderr");
  return [a]() {
    namespace fs = std::filesystem;
    if (!fs::is_directory(a->dir)) throw IOError(fmt::format("{}: not a folder", a->dir));
    std::vector<fs::path> meshes;
    for (const auto& entry : fs::directory_iterator(a->dir))
      if (entry.is_regular_file() && is_mesh(entry.path())) meshes.push_back(entry.path());
    std::sort(meshes.begin(), meshes.end());
    std::error_code ec;
    fs::create_directories(a->out, ec);
    if (ec) throw IOError(fmt::format("{}: cannot create: {}", a->out, ec.message()));
    std::vector<Row> rows(meshes.size());
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex print;
    auto work = [&]() {
      for (std::size_t i; (i = next++) < meshes.size();) {
        const fs::path& path = meshes[i];
        Row& row = rows[i];
        row.mesh = path.filename().string();
        const fs::path dir = fs::path(a->out) / path.filename();  // unique in a folder (a.obj, a.ply)
        MapArgs m;
        m.mesh = path.string();
        m.to = a->to;
        m.silent = true;
        m.checks = a->checks;
        m.out = (dir / (path.stem().string() + "_uv.obj")).string();
        m.report = (dir / "report.json").string();
        if (!a->no_pictures) {
          m.svg = (dir / "domain.svg").string();
          m.png = (dir / "checkerboard.png").string();
        }
        const auto start = std::chrono::steady_clock::now();
        try {
          fs::create_directories(dir);
          nlohmann::json j;
          row.exit_code = run_map(m, &j);
          row.status = j.value("status", "");
          row.target = j.value("target", "");
          row.message = j.value("message", "");
          if (j.contains("topology")) {
            const auto& t = j["topology"];
            row.topology = fmt::format("V={} F={} genus={} boundaries={}", t.value("vertices", 0),
                                       t.value("faces", 0), t.value("genus", 0), t.value("boundaries", 0));
          }
          if (j.contains("distortion")) {
            row.qc_mean = j["distortion"].value("qc_mean", 0.0);
            row.qc_max = j["distortion"].value("qc_max", 0.0);
            row.flipped = j["distortion"].value("flipped_faces", 0LL);
          }
          row.invariants = invariants_of(j);
        } catch (...) {
          const Failure f = classify_current_exception();
          row.exit_code = f.code;
          row.status = "error";
          row.message = f.message;
        }
        std::replace(row.message.begin(), row.message.end(), '\n', ' ');
        std::error_code gone;  // this worker's own folder: no other mesh writes there
        if (fs::is_directory(dir, gone) && fs::is_empty(dir, gone)) fs::remove(dir, gone);
        row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const std::size_t k = ++done;
        if (!a->quiet) {
          const std::lock_guard<std::mutex> lock(print);
          fmt::print(stderr, "[{}/{}] {}: {}{} ({:.2f} s)\n", k, meshes.size(), row.mesh, row.status,
                     row.message.empty() ? "" : ": " + row.message.substr(0, 120), row.seconds);
        }
      }
    };
    std::vector<std::thread> pool;
    const int n = std::max(1, std::min<int>(a->jobs, static_cast<int>(meshes.size())));
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    std::string table = "mesh,topology,target,status,exit_code,invariants,qc_mean,qc_max,flipped_faces,seconds,message\n";
    int failed = 0;
    for (const Row& r : rows) {
      failed += r.exit_code != 0;
      table += fmt::format("{},{},{},{},{},{},{},{},{},{:.3f},{}\n", csv(r.mesh), csv(r.topology),
                           csv(r.target), csv(r.status), r.exit_code, csv(r.invariants),
                           r.flipped < 0 ? std::string() : fmt::format("{:.6g}", r.qc_mean),
                           r.flipped < 0 ? std::string() : fmt::format("{:.6g}", r.qc_max),
                           r.flipped < 0 ? std::string() : std::to_string(r.flipped), r.seconds,
                           csv(r.message));
    }
    write_file_atomic((fs::path(a->out) / "summary.csv").string(), table);
    if (!a->quiet)
      fmt::print(stderr, "ricci batch: {} meshes, {} mapped, {} failed; {}/summary.csv\n",
                 meshes.size(), meshes.size() - static_cast<std::size_t>(failed), failed, a->out);
    return failed ? 1 : 0;
  };
}

}  // namespace ricci::cli
