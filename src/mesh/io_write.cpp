// Mesh writers. The whole file is formatted into one buffer (std::to_chars: shortest round-trip
// doubles, no locale) and written with one system call into a temporary file that is then
// renamed over the target, so readers of the target never see a partial file.
#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <system_error>
#include <unordered_map>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace {

void validate(const TriangleMesh& mesh, const WriteOptions& options) {
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!io_detail::is_finite(mesh.positions[i])) {
      const Vec3& p = mesh.positions[i];
      throw InvalidInput(
          fmt::format("write_mesh: vertex {} has a non-finite coordinate ({}, {}, {})", i, p.x(),
                      p.y(), p.z()));
    }
  }
  const auto nv = static_cast<long long>(mesh.positions.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (const int v : mesh.triangles[f]) {
      if (v < 0 || v >= nv) {
        throw InvalidInput(
            fmt::format("write_mesh: face {} has vertex index {} but the mesh has "
                        "{} vertices",
                        f, v, nv));
      }
    }
  }
  if (!options.corner_uvs.empty()) {
    if (options.corner_uvs.size() != 3 * mesh.triangles.size()) {
      throw InvalidInput(fmt::format("write_mesh: {} corner UVs for {} faces (need 3 per face)",
                                     options.corner_uvs.size(), mesh.triangles.size()));
    }
    for (std::size_t c = 0; c < options.corner_uvs.size(); ++c) {
      const Vec2& uv = options.corner_uvs[c];
      if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) {
        throw InvalidInput(
            fmt::format("write_mesh: corner {} (face {}, corner {}) has a "
                        "non-finite UV ({}, {})",
                        c, c / 3, c % 3, uv.x(), uv.y()));
      }
    }
  }
}

class TextBuffer {
 public:
  explicit TextBuffer(std::size_t expected) { out_.reserve(expected); }
  TextBuffer& operator<<(std::string_view s) {
    out_.append(s);
    return *this;
  }
  TextBuffer& operator<<(char c) {
    out_.push_back(c);
    return *this;
  }
  TextBuffer& operator<<(double v) { return number(v); }
  TextBuffer& operator<<(long long v) { return number(v); }
  TextBuffer& operator<<(int v) { return number(v); }
  TextBuffer& operator<<(std::size_t v) { return number(v); }
  std::string& str() { return out_; }

 private:
  template <typename T>
  TextBuffer& number(T v) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
    out_.append(buffer, result.ptr);
    return *this;
  }
  std::string out_;
};

void append_vertices(TextBuffer& out, const TriangleMesh& mesh, std::string_view prefix) {
  for (const Vec3& p : mesh.positions)
    out << prefix << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
}

std::string format_obj(const TriangleMesh& mesh, std::span<const Vec2> corner_uvs) {
  TextBuffer out(mesh.positions.size() * 60 + mesh.triangles.size() * 40);
  out << "# written by Ricci\n";
  append_vertices(out, mesh, "v ");
  if (corner_uvs.empty()) {
    for (const Triangle& t : mesh.triangles) {
      out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
    }
    return std::move(out.str());
  }

  // One `vt` per distinct (vertex, uv): corners sharing both share the line, so a seam shows
  // as a vertex with several `vt`.
  struct Key {
    int vertex;
    std::uint64_t u;
    std::uint64_t v;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = static_cast<std::uint64_t>(k.vertex) * 0x9e3779b97f4a7c15ULL;
      h ^= k.u + 0xbf58476d1ce4e5b9ULL + (h << 6) + (h >> 2);
      h ^= k.v + 0x94d049bb133111ebULL + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<Key, long long, KeyHash> texture_index;
  texture_index.reserve(corner_uvs.size());
  std::vector<long long> corner_texture(corner_uvs.size());
  for (std::size_t c = 0; c < corner_uvs.size(); ++c) {
    const Vec2& uv = corner_uvs[c];
    // Adding 0.0 turns -0.0 into 0.0, which is the same UV.
    const Key key{mesh.triangles[c / 3][c % 3], std::bit_cast<std::uint64_t>(uv.x() + 0.0),
                  std::bit_cast<std::uint64_t>(uv.y() + 0.0)};
    const auto [it, inserted] =
        texture_index.try_emplace(key, static_cast<long long>(texture_index.size()) + 1);
    if (inserted) out << "vt " << uv.x() << ' ' << uv.y() << '\n';
    corner_texture[c] = it->second;
  }
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    out << 'f';
    for (std::size_t k = 0; k < 3; ++k) {
      out << ' ' << mesh.triangles[f][k] + 1 << '/' << corner_texture[3 * f + k];
    }
    out << '\n';
  }
  return std::move(out.str());
}

std::string format_off(const TriangleMesh& mesh) {
  TextBuffer out(mesh.positions.size() * 60 + mesh.triangles.size() * 30);
  out << "OFF\n" << mesh.positions.size() << ' ' << mesh.triangles.size() << " 0\n";
  append_vertices(out, mesh, "");
  for (const Triangle& t : mesh.triangles) {
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  }
  return std::move(out.str());
}

std::string ply_header(const TriangleMesh& mesh, bool binary) {
  return fmt::format(
      "ply\nformat {} 1.0\ncomment written by Ricci\nelement vertex {}\nproperty double x\n"
      "property double y\nproperty double z\nelement face {}\n"
      "property list uchar int vertex_indices\nend_header\n",
      binary ? "binary_little_endian" : "ascii", mesh.positions.size(), mesh.triangles.size());
}

std::string format_ply_ascii(const TriangleMesh& mesh) {
  TextBuffer out(mesh.positions.size() * 60 + mesh.triangles.size() * 30);
  out << ply_header(mesh, /*binary=*/false);
  append_vertices(out, mesh, "");
  for (const Triangle& t : mesh.triangles) {
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  }
  return std::move(out.str());
}

template <typename T>
char* store_little_endian(char* p, T value) {
  if constexpr (std::endian::native == std::endian::big) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<char>(bytes[sizeof(T) - 1 - i]);
  } else {
    std::memcpy(p, &value, sizeof(T));
  }
  return p + sizeof(T);
}

std::string format_ply_binary(const TriangleMesh& mesh) {
  std::string out = ply_header(mesh, /*binary=*/true);
  const std::size_t header_size = out.size();
  out.resize(header_size + 24 * mesh.positions.size() + 13 * mesh.triangles.size());
  char* p = out.data() + header_size;
  for (const Vec3& v : mesh.positions) {
    for (int k = 0; k < 3; ++k) p = store_little_endian(p, v[k]);
  }
  for (const Triangle& t : mesh.triangles) {
    *p++ = 3;
    for (const int v : t) p = store_little_endian(p, static_cast<std::int32_t>(v));
  }
  return out;
}

[[noreturn]] void fail_write(const std::filesystem::path& path, std::string_view what, int error) {
  throw IOError(fmt::format("{}: cannot write: {}: {}", path.string(), what, std::strerror(error)));
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  std::random_device random;
  std::string temp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp = fmt::format("{}.tmp{:08x}", path.string(), random());
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) fail_write(path, "cannot create " + temp, errno);
  }
  if (fd < 0) fail_write(path, "cannot create a temporary file", EEXIST);

  const auto abandon = [&](std::string_view what, int error) {
    if (fd >= 0) ::close(fd);
    ::unlink(temp.c_str());
    fail_write(path, what, error);
  };
  for (std::size_t written = 0; written < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("write to " + temp, errno);
    }
    written += static_cast<std::size_t>(n);
  }
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) abandon("close " + temp, errno);
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) abandon("rename " + temp, ec.value());
}

MeshFormat writable_format(const std::filesystem::path& path) {
  const MeshFormat format = format_from_extension(path);
  if (format == MeshFormat::stl) {
    throw FormatError(
        fmt::format("{}: writing STL is not supported (use .obj, .off or .ply)", path.string()));
  }
  return format;
}

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                const WriteOptions& options) {
  const MeshFormat format = writable_format(path);
  validate(mesh, options);
  std::string bytes;
  switch (format) {
    case MeshFormat::obj:
      bytes = format_obj(mesh, options.corner_uvs);
      break;
    case MeshFormat::off:
      bytes = format_off(mesh);
      break;
    case MeshFormat::ply:
      bytes = options.binary ? format_ply_binary(mesh) : format_ply_ascii(mesh);
      break;
    case MeshFormat::stl:
      break;
  }
  write_file_atomically(path, bytes);
}

}  // namespace ricci
