// Read throughput of the mesh readers: every mesh in ../shared/meshes (RICCI_SHARED_MESHES
// overrides the folder), and a generated 1M-triangle torus written as binary PLY, ASCII OBJ and
// binary STL. Each file is read three times and the best time is reported, so the table shows
// parsing speed with the file in the page cache, not disk speed.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace {

namespace fs = std::filesystem;

// An n x m grid on a torus: 2nm triangles, nm vertices, every vertex shared by six triangles.
ricci::TriangleMesh torus(int n, int m) {
  ricci::TriangleMesh mesh;
  mesh.positions.reserve(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    for (int j = 0; j < m; ++j) {
      const double v = 2 * std::numbers::pi * j / m;
      mesh.positions.emplace_back((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u),
                                  std::sin(v));
    }
  }
  const auto id = [&](int i, int j) { return (i % n) * m + (j % m); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return mesh;
}

// write_mesh does not write STL, so the benchmark writes its own binary STL.
void write_binary_stl(const fs::path& path, const ricci::TriangleMesh& mesh) {
  std::string out(80, ' ');
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (const ricci::Triangle& t : mesh.triangles) {
    float record[12] = {};
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) {
        record[3 + 3 * c + k] =
            static_cast<float>(mesh.positions[static_cast<std::size_t>(t[c])][k]);
      }
    }
    out.append(reinterpret_cast<const char*>(record), sizeof record);
    out.append(2, '\0');
  }
  std::ofstream(path, std::ios::binary).write(out.data(), static_cast<std::streamsize>(out.size()));
}

void measure(const fs::path& path, const std::string& label) {
  double best = INFINITY;
  ricci::ReadResult result;
  try {
    for (int run = 0; run < 3; ++run) {
      const auto start = std::chrono::steady_clock::now();
      result = ricci::read_mesh(path);
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  } catch (const ricci::Error& e) {
    std::printf("%-34s  FAILED: %s\n", label.c_str(), e.what());
    return;
  }
  const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
  std::printf("%-34s %-6s %8.2f %9d %9zu %9.4f %9.1f\n", label.c_str(),
              ricci::to_string(result.format), mb, result.mesh.num_vertices(), result.input_faces,
              best, mb / best);
}

void print_header() {
  std::printf("%-34s %-6s %8s %9s %9s %9s %9s\n", "file", "format", "MB", "vertices", "faces",
              "read s", "MB/s");
}

}  // namespace

int main() {
  fs::path shared = RICCI_SHARED_MESHES_DIR;
  if (const char* env = std::getenv("RICCI_SHARED_MESHES")) shared = env;

  print_header();
  if (fs::is_directory(shared)) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(shared)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl") {
        files.push_back(entry.path());
      }
    }
    // Largest first: those are the rows that matter.
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
      return fs::file_size(a) > fs::file_size(b);
    });
    for (const fs::path& file : files) measure(file, file.filename().string());
  } else {
    std::printf("(shared meshes not found at %s: skipping them; set RICCI_SHARED_MESHES)\n",
                shared.c_str());
  }

  const fs::path dir = fs::temp_directory_path() / ("ricci_bench_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const ricci::TriangleMesh mesh = torus(1000, 500);
  std::printf("\ngenerated torus: %d vertices, %d triangles\n", mesh.num_vertices(),
              mesh.num_faces());
  print_header();
  try {
    ricci::write_mesh(dir / "torus_1M.ply", mesh);
    ricci::write_mesh(dir / "torus_1M.obj", mesh);
    write_binary_stl(dir / "torus_1M.stl", mesh);
    measure(dir / "torus_1M.ply", "torus_1M.ply (binary LE, double)");
    measure(dir / "torus_1M.obj", "torus_1M.obj (ASCII)");
    measure(dir / "torus_1M.stl", "torus_1M.stl (binary, welded)");
  } catch (const ricci::Error& e) {
    std::printf("generating the torus files failed: %s\n", e.what());
  }
  fs::remove_all(dir);
  return 0;
}
