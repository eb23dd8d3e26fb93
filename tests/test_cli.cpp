// The `ricci` command as a user meets it: the JSON contract of `info`, exit codes, messages, the
// malformed-file corpus under a 1 GB address-space limit and a timeout, and `repair`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "fixtures.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/validate.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `ricci ARGS` with at most 1 GB of address space and 60 s, capturing both streams.
CliRun ricci(const std::string& args) {
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("ricci_cli_" + std::to_string(::getpid()) + "_" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string err_path = tmp.string() + ".err";
  const std::string cmd =
      "ulimit -v 1048576; timeout 60 " + test::cli_path().string() + " " + args + " 2>" + err_path;
  CliRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;)
    r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = slurp(err_path);
  std::filesystem::remove(err_path);
  return r;
}

std::string quoted(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

TEST(Cli, InfoJsonHasTheContractKeys) {
  const CliRun r = ricci("info " + quoted(test::data_dir() / "cat_head.obj") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 131);
  EXPECT_EQ(j["faces"], 248);
  EXPECT_EQ(j["edges"], 378);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["boundaries"], 1);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["euler"], 1);
  EXPECT_EQ(j["nonmanifold_edges"], 0);
  EXPECT_EQ(j["nonmanifold_vertices"], 0);
  EXPECT_EQ(j["degenerate_faces"], 0);
  EXPECT_EQ(j["duplicate_vertices"], 0);
  EXPECT_EQ(j["manifold"], true);
  EXPECT_EQ(j["oriented_manifold"], true);
}

TEST(Cli, InfoTextNamesTopologyAndDefects) {
  const CliRun torus = ricci("info " + quoted(test::data_dir() / "torus.obj"));
  ASSERT_EQ(torus.code, 0) << torus.err;
  EXPECT_NE(torus.out.find("chi 0: torus"), std::string::npos) << torus.out;
  EXPECT_NE(torus.out.find("defects: none"), std::string::npos) << torus.out;
  const CliRun vierbein = ricci("info " + quoted(test::data_dir() / "triple_vierbein.obj"));
  ASSERT_EQ(vierbein.code, 0) << vierbein.err;
  EXPECT_NE(vierbein.out.find("20 non-manifold edges"), std::string::npos) << vierbein.out;
  EXPECT_NE(vierbein.out.find("ricci repair"), std::string::npos) << vierbein.out;
  const CliRun moebius = ricci("info " + quoted(test::data_dir() / "moebius.obj") + " --json");
  ASSERT_EQ(moebius.code, 0);
  const auto mj = nlohmann::json::parse(moebius.out);
  EXPECT_EQ(mj["orientable"], false);
  EXPECT_TRUE(mj["genus"].is_null());
  EXPECT_EQ(mj["crosscaps"], 1);
  EXPECT_EQ(mj["manifold"], true);
  EXPECT_EQ(mj["oriented_manifold"], false);
}

TEST(Cli, ExitCodes) {
  const CliRun missing = ricci("info /nonexistent/mesh.obj");
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("/nonexistent/mesh.obj"), std::string::npos) << missing.err;
  EXPECT_EQ(ricci("").code, 2);
  EXPECT_EQ(ricci("info").code, 2);
  EXPECT_EQ(ricci("info " + quoted(test::data_dir() / "cat_head.obj") + " --bogus").code, 2);
  EXPECT_EQ(ricci("frobnicate x").code, 2);
  EXPECT_EQ(ricci("--help").code, 0);
  EXPECT_EQ(ricci("info " + quoted(test::data_dir() / "LICENSES.md")).code, 2);  // not a mesh
  EXPECT_EQ(ricci("info " + quoted(test::data_dir())).code, 2);                  // a directory
  EXPECT_EQ(ricci("info /dev/null.obj").code, 3);                                // cannot open
}

TEST(Cli, EveryMalformedFileIsRejectedWithAMessage) {
  const auto dir = test::data_dir() / "malformed";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().filename().string());
    ++files;
    const CliRun r = ricci("info " + quoted(entry.path()));
    EXPECT_TRUE(r.code == 2 || r.code == 3) << "exit " << r.code << "\n" << r.err;
    EXPECT_NE(r.err.find(entry.path().filename().string()), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_GE(files, 30);
}

TEST(Cli, RepairWritesAManifoldAndSaysWhatChanged) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("ricci_repair_" + std::to_string(::getpid()) + ".ply");
  const CliRun r =
      ricci("repair " + quoted(test::data_dir() / "hourglass_ico.obj") + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("split 1 non-manifold vertex"), std::string::npos) << r.out;
  const ValidationReport v = validate_mesh(read_mesh(out).mesh);
  EXPECT_TRUE(v.is_oriented_manifold());
  EXPECT_EQ(v.components, 2);
  std::filesystem::remove(out);

  // An unwritable target: exit 3, and nothing left behind.
  const auto bad = std::filesystem::temp_directory_path() / "ricci_no_such_dir" / "x.ply";
  EXPECT_EQ(ricci("repair " + quoted(test::data_dir() / "cat_head.obj") + " " + quoted(bad)).code,
            3);
  EXPECT_FALSE(std::filesystem::exists(bad));
  const auto unknown = std::filesystem::temp_directory_path() / "ricci_out.xyz";
  EXPECT_EQ(
      ricci("repair " + quoted(test::data_dir() / "cat_head.obj") + " " + quoted(unknown)).code, 2);
  EXPECT_FALSE(std::filesystem::exists(unknown));
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

// Angles re-derived from the written lengths alone, with the plain Euclidean cosine law.
TEST(CliFlow, MetricOutReproducesTheTargetCurvature) {
  const auto tmp = std::filesystem::temp_directory_path();
  const auto metric = tmp / ("ricci_metric_" + std::to_string(::getpid()) + ".txt");
  const auto report = tmp / ("ricci_flow_" + std::to_string(::getpid()) + ".json");
  const CliRun r = ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") +
                         " --target uniform --metric-out " + quoted(metric) + " --report " +
                         quoted(report) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["topology"]["genus"], 0);
  EXPECT_LE(j["max_curvature_error"].get<double>(), 1e-10);
  std::ifstream in(metric);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "# geometry euclidean");
  std::vector<double> angle_sum(829, 0.0);
  int faces = 0;
  for (int i, jv, k; in >> i >> jv >> k;) {
    double lij, ljk, lki;
    in >> lij >> ljk >> lki;
    ++faces;
    // Angle at i is opposite jk, and so on.
    auto angle = [](double opposite, double a, double b) {
      return std::acos((a * a + b * b - opposite * opposite) / (2 * a * b));
    };
    angle_sum[i] += angle(ljk, lij, lki);
    angle_sum[jv] += angle(lki, lij, ljk);
    angle_sum[k] += angle(lij, ljk, lki);
  }
  EXPECT_EQ(faces, 1654);
  const double target = 4 * std::acos(-1.0) / 829;
  for (double s : angle_sum) EXPECT_NEAR(2 * std::acos(-1.0) - s, target, 1e-9);
  std::filesystem::remove(metric);
  std::filesystem::remove(report);
}

TEST(CliFlow, RefusesBadInputWithExitCode2) {
  const CliRun nonmanifold = ricci("flow " + quoted(test::data_dir() / "hourglass_ico.obj"));
  EXPECT_EQ(nonmanifold.code, 2);
  EXPECT_NE(nonmanifold.err.find("non-manifold vertices"), std::string::npos) << nonmanifold.err;
  EXPECT_NE(nonmanifold.err.find("ricci repair"), std::string::npos) << nonmanifold.err;
  // A genus-0 mesh has no hyperbolic metric with zero curvature.
  const CliRun hyper = ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") +
                             " --geometry hyperbolic --target flat");
  EXPECT_EQ(hyper.code, 2);
  EXPECT_NE(hyper.err.find("Gauss-Bonnet"), std::string::npos) << hyper.err;
  EXPECT_EQ(ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") + " --scheme bogus").code,
            2);
  EXPECT_EQ(ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") + " --tol -1").code, 2);
  // A target file whose curvatures violate Gauss-Bonnet.
  const auto targets = std::filesystem::temp_directory_path() /
                       ("ricci_targets_" + std::to_string(::getpid()) + ".txt");
  { std::ofstream(targets) << "0 1.0\n5 2.0\n"; }
  const CliRun gb = ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") + " --target " +
                          quoted(targets));
  EXPECT_EQ(gb.code, 2);
  EXPECT_NE(gb.err.find("Gauss-Bonnet"), std::string::npos) << gb.err;
  { std::ofstream(targets) << "0 1.0\n999999 2.0\n"; }
  const CliRun range = ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") + " --target " +
                             quoted(targets));
  EXPECT_EQ(range.code, 2);
  EXPECT_NE(range.err.find(":2: vertex 999999 out of range"), std::string::npos) << range.err;
  std::filesystem::remove(targets);
}

TEST(CliFlow, NotConvergedExitsOneWithReport) {
  const auto report = std::filesystem::temp_directory_path() /
                      ("ricci_flow_fail_" + std::to_string(::getpid()) + ".json");
  const auto metric = std::filesystem::temp_directory_path() /
                      ("ricci_flow_fail_" + std::to_string(::getpid()) + ".txt");
  const CliRun r =
      ricci("flow " + quoted(test::data_dir() / "spot_lowres.obj") +
            " --max-iter 1 --quiet --report " + quoted(report) + " --metric-out " + quoted(metric));
  EXPECT_EQ(r.code, 1);
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["status"], "max_iterations");
  EXPECT_GT(j["max_curvature_error"].get<double>(), 1e-10);
  EXPECT_FALSE(std::filesystem::exists(metric));
  std::filesystem::remove(report);
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

TEST(CliMap, DiskWritesUvObjDomainAndReport) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto obj = tmp / ("ricci_map_" + tag + ".obj");
  const auto domain = tmp / ("ricci_domain_" + tag + ".ply");
  const auto report = tmp / ("ricci_map_" + tag + ".json");
  const CliRun r =
      ricci("map " + quoted(test::data_dir() / "cat_head.obj") + " -o " + quoted(obj) +
            " --domain-out " + quoted(domain) + " --report " + quoted(report) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["target"], "disk");
  EXPECT_EQ(j["distortion"]["flipped_faces"], 0);
  EXPECT_LE(j["max_curvature_error"].get<double>(), 1e-10);
  for (const char* key : {"topology", "newton_iterations", "flips", "seconds", "distortion",
                          "factorizations", "cg_iterations", "flow_precision", "phases_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["flow_precision"], "double");
  EXPECT_GE(j["factorizations"].get<int>(), 1);
  EXPECT_LE(j["factorizations"].get<int>(), j["newton_iterations"].get<int>());
  // The phases are the run's parts: each non-negative, the flow and layout within the map's
  // seconds.
  double parts = 0;
  for (const char* phase : {"read", "validation", "flow", "layout", "output"}) {
    ASSERT_TRUE(j["phases_s"].contains(phase)) << phase;
    EXPECT_GE(j["phases_s"][phase].get<double>(), 0.0) << phase;
    parts += j["phases_s"][phase].get<double>();
  }
  EXPECT_LE(j["phases_s"]["flow"].get<double>() + j["phases_s"]["layout"].get<double>(),
            j["seconds"].get<double>() + 1e-9);
  EXPECT_GT(parts, 0.0);
  // The flow's own parts fit inside its seconds.
  double flow_parts = 0;
  for (const char* part : {"assembly", "factorization", "solve", "line_search"}) {
    ASSERT_TRUE(j["flow_phases_s"].contains(part)) << part;
    EXPECT_GE(j["flow_phases_s"][part].get<double>(), 0.0) << part;
    flow_parts += j["flow_phases_s"][part].get<double>();
  }
  EXPECT_LE(flow_parts, j["phases_s"]["flow"].get<double>() + 1e-9);
  // The OBJ carries one vt per vertex (no seams in a disk map), all inside the unit disk.
  std::ifstream in(obj);
  int vt = 0, f = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("vt ", 0) == 0) {
      ++vt;
      double u = 0, v = 0;
      std::sscanf(line.c_str(), "vt %lf %lf", &u, &v);
      EXPECT_LE(u * u + v * v, 1 + 1e-8);
    }
    if (line.rfind("f ", 0) == 0) {
      ++f;
      EXPECT_NE(line.find('/'), std::string::npos);
    }
  }
  EXPECT_EQ(vt, 131);
  EXPECT_EQ(f, 248);
  const TriangleMesh d = read_mesh(domain).mesh;
  ASSERT_EQ(d.num_vertices(), 131);
  for (const Vec3& p : d.positions) EXPECT_EQ(p.z(), 0.0);
  for (const auto& p : {obj, domain, report}) std::filesystem::remove(p);
}

TEST(CliMap, AutoFallsBackToTheFreeBoundaryFlatteningWhereTheDiskMapCrowds) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto obj = tmp / ("ricci_maze_" + tag + ".obj");
  const auto report = tmp / ("ricci_maze_" + tag + ".json");
  const std::string maze = quoted(dir / "maze.obj");
  // Asked for the unit disk, the maze fails and says it crowds.
  const CliRun disk = ricci("map " + maze + " --to disk --report " + quoted(report) + " --quiet");
  EXPECT_EQ(disk.code, 1) << disk.err;
  EXPECT_NE(disk.err.find("crowds"), std::string::npos) << disk.err;
  // --to auto takes the free-boundary flattening instead, and says why.
  const CliRun r =
      ricci("map " + maze + " -o " + quoted(obj) + " --report " + quoted(report) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["target"], "free_boundary");
  EXPECT_EQ(j["auto_fallback"]["from"], "disk");
  EXPECT_TRUE(j["auto_fallback"]["used"].get<bool>());
  EXPECT_NE(j["auto_fallback"]["reason"].get<std::string>().find("crowds"), std::string::npos);
  EXPECT_EQ(j["distortion"]["flipped_faces"], 0);
  EXPECT_LE(j["max_curvature_error"].get<double>(), 1e-10);
  EXPECT_FALSE(j.contains("overlap_edges"));
  EXPECT_GT(j["boundary_length"].get<double>(), 0.0);
  for (const auto& p : {obj, report}) std::filesystem::remove(p);
}

TEST(CliMap, FreeBoundaryOverlapExitsOneNamingTheCrossingEdges) {
  // A slowly rising strip making 1.5 turns: its flattening is locally injective and overlaps.
  const TriangleMesh s = test::spiral_ramp(1.5, 150);
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto in = tmp / ("ricci_spiral_" + tag + ".obj");
  const auto report = tmp / ("ricci_spiral_" + tag + ".json");
  write_mesh(in, s);
  const CliRun r =
      ricci("map " + quoted(in) + " --to free-boundary --report " + quoted(report) + " --quiet");
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["status"], "overlap");
  EXPECT_NE(j["message"].get<std::string>().find("cross"), std::string::npos);
  ASSERT_EQ(j["overlap_edges"].size(), 2u);
  for (const auto& e : j["overlap_edges"]) {  // vertex pairs of the mesh
    ASSERT_EQ(e.size(), 2u);
    EXPECT_NE(e[0].get<int>(), e[1].get<int>());
    EXPECT_LT(e[1].get<int>(), s.num_vertices());
  }
  const std::string first_edge = std::to_string(j["overlap_edges"][0][0].get<int>()) + "-" +
                                 std::to_string(j["overlap_edges"][0][1].get<int>());
  EXPECT_NE(j["message"].get<std::string>().find(first_edge), std::string::npos);
  for (const auto& p : {in, report}) std::filesystem::remove(p);
}

TEST(CliMap, PicturesOfTheDomainAndTheCheckerboard) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto svg = tmp / ("ricci_map_" + tag + ".svg");
  const auto png = tmp / ("ricci_map_" + tag + ".png");
  const CliRun r = ricci("map " + quoted(test::data_dir() / "cat_head.obj") + " --svg " +
                         quoted(svg) + " --png " + quoted(png) + " --checks 8 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s = slurp(svg);
  int polygons = 0;
  for (std::size_t p = s.find("<polygon"); p != std::string::npos; p = s.find("<polygon", p + 1)) ++polygons;
  EXPECT_EQ(polygons, 248);  // one per face
  EXPECT_NE(s.find("class=\"circle\""), std::string::npos);  // the unit circle of the disk
  EXPECT_NE(s.find("id=\"boundary\""), std::string::npos);
  const std::string p = slurp(png);
  ASSERT_GT(p.size(), 1000u);
  EXPECT_EQ(p.substr(1, 3), "PNG");
  // A failed map writes no picture.
  const CliRun bad = ricci("map " + quoted(test::data_dir() / "cat_head.obj") +
                           " --max-iter 1 --svg " + quoted(std::filesystem::path(svg.string() + ".2")) + " --quiet");
  EXPECT_EQ(bad.code, 1);
  EXPECT_FALSE(std::filesystem::exists(svg.string() + ".2"));
  for (const auto& f : {svg, png}) std::filesystem::remove(f);
}

// `ricci batch` maps every mesh of a folder, keeps going past failures and writes one summary
// row per mesh, with outputs only for the meshes that mapped.
TEST(CliBatch, MapsAFolderPastFailuresWithASummary) {
  namespace fs = std::filesystem;
  const fs::path in = fs::temp_directory_path() / ("ricci_batch_in_" + std::to_string(::getpid()));
  const fs::path out = fs::temp_directory_path() / ("ricci_batch_out_" + std::to_string(::getpid()));
  fs::remove_all(in);
  fs::remove_all(out);
  fs::create_directories(in);
  for (const char* name : {"cat_head.obj", "torus.obj", "moebius.obj"})
    fs::copy_file(test::data_dir() / name, in / name);
  fs::copy_file(test::data_dir() / "hemisphere.obj", in / "torus.OBJ");  // same stem as torus.obj
  {
    std::ofstream bad(in / "broken.off");
    bad << "OFF\n3 1 0\n0 0 0\n1 0 0\n";  // truncated
  }
  std::ofstream(in / "notes.txt") << "not a mesh\n";
  const CliRun r = ricci("batch " + quoted(in) + " --out " + quoted(out) + " --jobs 2 --quiet");
  EXPECT_EQ(r.code, 1) << r.err;  // some meshes failed
  std::ifstream csv(out / "summary.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);  // header + 5 meshes (notes.txt is no mesh)
  EXPECT_EQ(lines[0].rfind("mesh,topology,target,status,exit_code,invariants", 0), 0u);
  auto row = [&](const std::string& name) {
    for (const auto& l : lines)
      if (l.rfind(name + ",", 0) == 0) return l;
    return std::string();
  };
  EXPECT_NE(row("cat_head.obj").find(",disk,converged,0,"), std::string::npos) << row("cat_head.obj");
  EXPECT_NE(row("torus.obj").find(",torus,converged,0,tau_reduced="), std::string::npos) << row("torus.obj");
  EXPECT_NE(row("torus.OBJ").find(",disk,converged,0,"), std::string::npos) << row("torus.OBJ");
  EXPECT_TRUE(fs::exists(out / "torus.OBJ" / "report.json"));  // its own folder
  EXPECT_NE(row("moebius.obj").find(",error,2,"), std::string::npos) << row("moebius.obj");
  EXPECT_NE(row("moebius.obj").find("orient"), std::string::npos) << row("moebius.obj");
  EXPECT_NE(row("broken.off").find(",error,2,"), std::string::npos) << row("broken.off");
  EXPECT_TRUE(fs::exists(out / "cat_head.obj" / "report.json"));
  EXPECT_TRUE(fs::exists(out / "cat_head.obj" / "cat_head_uv.obj"));
  EXPECT_TRUE(fs::exists(out / "torus.obj" / "checkerboard.png"));
  EXPECT_TRUE(fs::exists(out / "torus.obj" / "domain.svg"));
  EXPECT_FALSE(fs::exists(out / "moebius.obj"));  // nothing written for a mesh that failed
  fs::remove_all(in);
  fs::remove_all(out);
}

// The batch's summary says when --to auto took the free-boundary fallback (the maze), and says
// nothing of it for a mesh whose disk map was kept (cat_head).
TEST(CliBatch, SummaryNamesTheFreeBoundaryFallback) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  namespace fs = std::filesystem;
  const std::string tag = std::to_string(::getpid());
  const fs::path in = fs::temp_directory_path() / ("ricci_batch_fb_in_" + tag);
  const fs::path out = fs::temp_directory_path() / ("ricci_batch_fb_out_" + tag);
  fs::remove_all(in);
  fs::remove_all(out);
  fs::create_directories(in);
  fs::copy_file(dir / "maze.obj", in / "maze.obj");
  fs::copy_file(test::data_dir() / "cat_head.obj", in / "cat_head.obj");
  const CliRun r =
      ricci("batch " + quoted(in) + " --out " + quoted(out) + " --no-pictures --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream csv(out / "summary.csv");
  std::string maze, cat;
  for (std::string line; std::getline(csv, line);) {
    if (line.rfind("maze.obj,", 0) == 0) maze = line;
    if (line.rfind("cat_head.obj,", 0) == 0) cat = line;
  }
  EXPECT_NE(maze.find(",free_boundary,converged,0,"), std::string::npos) << maze;
  EXPECT_NE(maze.find("free_boundary_fallback=used"), std::string::npos) << maze;
  EXPECT_NE(cat.find(",disk,converged,0,"), std::string::npos) << cat;
  EXPECT_EQ(cat.find("fallback"), std::string::npos) << cat;
  fs::remove_all(in);
  fs::remove_all(out);
}

TEST(CliMap, RefusesBadCornersTopologiesAndOutputs) {
  const CliRun bad =
      ricci("map " + quoted(test::data_dir() / "cat_head.obj") + " --to rectangle --corners 0,1,2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("four vertex indices"), std::string::npos) << bad.err;
  const CliRun inside = ricci("map " + quoted(test::data_dir() / "hemisphere.obj") +
                              " --to rectangle --corners 0,1,2,3");
  EXPECT_EQ(inside.code, 2);
  EXPECT_NE(inside.err.find("not on the boundary"), std::string::npos) << inside.err;
  const CliRun torus = ricci("map " + quoted(test::data_dir() / "torus.obj") + " --to disk");
  EXPECT_EQ(torus.code, 2);
  EXPECT_NE(torus.err.find("topological disk"), std::string::npos) << torus.err;
  // A torus with a hole maps by --to auto to a flat torus with a round hole.
  TriangleMesh holed = test::torus(24, 12);
  std::erase_if(holed.triangles, [](const Triangle& t) { return t[0] == 40 || t[1] == 40 || t[2] == 40; });
  const auto holed_path =
      std::filesystem::temp_directory_path() / ("ricci_holed_" + std::to_string(::getpid()) + ".obj");
  write_mesh(holed_path, holed);
  const std::filesystem::path holed_report = holed_path.string() + ".json";
  const CliRun handle = ricci("map " + quoted(holed_path) + " --quiet --report " + quoted(holed_report));
  EXPECT_EQ(handle.code, 0) << handle.err;
  const auto hj = nlohmann::json::parse(slurp(holed_report));
  EXPECT_EQ(hj["target"], "torus");  // genus 1 with a hole: a flat torus with a round hole
  EXPECT_EQ(hj["circles"].size(), 1u);
  EXPECT_EQ(hj["tau_reduced"].size(), 2u);
  const CliRun hyp = ricci("map " + quoted(holed_path) + " --to hyperbolic --quiet --report " +
                           quoted(holed_report));
  EXPECT_EQ(hyp.code, 0) << hyp.err;
  const auto hh = nlohmann::json::parse(slurp(holed_report));
  EXPECT_EQ(hh["boundary_lengths"].size(), 1u);  // chi = -1: also hyperbolic, geodesic boundary
  EXPECT_NEAR(hh["hyperbolic_area"].get<double>(), 2 * 3.14159265358979323846, 1e-8);
  std::filesystem::remove(holed_path);
  std::filesystem::remove(holed_report);
  const CliRun uv_ply = ricci("map " + quoted(test::data_dir() / "cat_head.obj") + " -o x.ply");
  EXPECT_EQ(uv_ply.code, 2);
}

}  // namespace
}  // namespace ricci

#include "fixtures.hpp"

namespace ricci {
namespace {

TEST(CliMap, CircleDomainReportListsCircles) {
  // A planar square with two square holes, written as OBJ: genus 0 with three boundaries.
  const TriangleMesh m = test::square_with_two_holes();
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto in = tmp / ("ricci_holes_" + tag + ".obj");
  const auto report = tmp / ("ricci_holes_" + tag + ".json");
  write_mesh(in, m);
  const CliRun r = ricci("map " + quoted(in) + " --report " + quoted(report) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["target"], "circle-domain");
  ASSERT_EQ(j["circles"].size(), 2u);
  for (const auto& c : j["circles"]) {
    const double x = c["center"][0], y = c["center"][1], radius = c["radius"];
    EXPECT_GT(radius, 0);
    EXPECT_LT(std::hypot(x, y) + radius, 1.0);
    EXPECT_TRUE(c.contains("boundary"));
  }
  // A half-turn about the centre swaps the two holes (and keeps the triangulation): equal radii.
  EXPECT_NEAR(j["circles"][0]["radius"].get<double>(), j["circles"][1]["radius"].get<double>(),
              1e-6);
  EXPECT_EQ(j["distortion"]["flipped_faces"], 0);
  std::filesystem::remove(in);
  std::filesystem::remove(report);
}

TEST(CliMap, TorusReportsTauAndWritesCopiesOfTheFundamentalDomain) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto report = tmp / ("ricci_torus_" + tag + ".json");
  const auto domain = tmp / ("ricci_torus_" + tag + ".obj");
  const auto in = test::data_dir() / "torus.obj";
  const CliRun r = ricci("map " + quoted(in) + " --report " + quoted(report) + " --domain-out " +
                         quoted(domain) + " --copies 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["target"], "torus");
  ASSERT_EQ(j["tau_reduced"].size(), 2u);
  const double re = j["tau_reduced"][0], im = j["tau_reduced"][1];
  EXPECT_LE(std::abs(re), 0.5 + 1e-12);
  EXPECT_GE(std::hypot(re, im), 1 - 1e-12);
  EXPECT_EQ(j["periods"].size(), 2u);
  EXPECT_EQ(j["deck_translations"][1], j["tau_reduced"]);
  const TriangleMesh d = read_mesh(domain).mesh;
  const TriangleMesh t = read_mesh(in).mesh;
  EXPECT_EQ(d.triangles.size(), 9 * t.triangles.size());
  std::filesystem::remove(report);
  std::filesystem::remove(domain);
}

TEST(CliMap, HyperbolicReportsTheFuchsianGroupAndWritesTiles) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto report = tmp / ("ricci_hyp_" + tag + ".json");
  const auto domain = tmp / ("ricci_hyp_" + tag + ".obj");
  const auto in = test::data_dir() / "double-torus.obj";
  const CliRun r = ricci("map " + quoted(in) + " --report " + quoted(report) + " --domain-out " +
                         quoted(domain) + " --copies 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["target"], "hyperbolic");
  EXPECT_EQ(j["genus"], 2);
  ASSERT_EQ(j["fuchsian_generators"].size(), 4u);
  EXPECT_LE(j["relation_error"].get<double>(), 1e-8);
  EXPECT_NEAR(j["hyperbolic_area"].get<double>(), 4 * 3.14159265358979323846, 1e-8);
  // The domain and its images under the 8 letters; every vertex inside the unit disk.
  const TriangleMesh d = read_mesh(domain).mesh;
  EXPECT_EQ(d.triangles.size(), 9 * read_mesh(in).mesh.triangles.size());
  for (const Vec3& p : d.positions) EXPECT_LT(std::hypot(p.x(), p.y()), 1.0);
  std::filesystem::remove(report);
  std::filesystem::remove(domain);
}

TEST(CliMap, ConesFileGivesTheRequestedAnglesOrARefusalNamingTheSum) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto cones = tmp / ("ricci_cones_" + tag + ".txt");
  const auto report = tmp / ("ricci_cones_" + tag + ".json");
  const auto in = test::data_dir() / "spot_lowres.obj";
  {
    std::ofstream out(cones);
    out << "10 3.141592653589793\n200 1.5707963267948966\n400 4.71238898038469\n600 "
           "3.141592653589793\n";
  }
  const CliRun ok = ricci("map " + quoted(in) + " --cones " + quoted(cones) + " --report " +
                          quoted(report) + " --quiet");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["target"], "cones");
  ASSERT_EQ(j["cones"].size(), 4u);
  for (const auto& c : j["cones"])
    EXPECT_NEAR(c["laid_out"].get<double>(), c["angle"].get<double>(), 1e-9);
  {
    std::ofstream out(cones);
    out << "10 3.141592653589793\n";
  }
  const CliRun bad = ricci("map " + quoted(in) + " --cones " + quoted(cones));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("Gauss-Bonnet"), std::string::npos) << bad.err;
  std::filesystem::remove(cones);
  std::filesystem::remove(report);
}

}  // namespace
}  // namespace ricci
