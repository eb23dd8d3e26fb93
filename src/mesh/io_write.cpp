// Mesh writers. The text (std::to_chars: shortest round-trip doubles, no locale) is formatted
// in parallel chunks and written in order, a bounded window of chunks at a time, into a temporary
// file that is then renamed over the target, so readers of the target never see a partial file.
// (Formatted whole, a 1M-face OBJ with UVs took a 143 MB buffer and another of 72 MB, each page
// of it faulted in fresh.) The temporary file exists while the text is formatted: an exception
// removes it, a killed process can leave it behind (named PATH.tmpXXXXXXXX).
#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <system_error>
#include <utility>
#include <vector>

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

[[noreturn]] void fail_write(const std::filesystem::path& path, std::string_view what, int error) {
  throw IOError(fmt::format("{}: cannot write: {}: {}", path.string(), what, std::strerror(error)));
}

// An open temporary file beside `path`, renamed over it by commit(); removed if never committed
// (an exception while writing leaves no file behind).
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
    std::random_device random;
    for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
      temp_ = fmt::format("{}.tmp{:08x}", path_.string(), random());
      fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd_ < 0 && errno != EEXIST) fail_write(path_, "cannot create " + temp_, errno);
    }
    if (fd_ < 0) fail_write(path_, "cannot create a temporary file", EEXIST);
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(temp_.c_str());
  }
  void write(std::string_view bytes) {
    for (std::size_t written = 0; written < bytes.size();) {
      const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail_write(path_, "write to " + temp_, errno);
      }
      written += static_cast<std::size_t>(n);
    }
  }
  void commit() {
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) fail_write(path_, "close " + temp_, errno);
    std::error_code ec;
    std::filesystem::rename(temp_, path_, ec);
    if (ec) fail_write(path_, "rename " + temp_, ec.value());
    committed_ = true;
  }

 private:
  std::filesystem::path path_;
  std::string temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Text passed on in order to a sink (the temporary file). items() formats item(buffer, i) for i
// in [0, n) in parallel chunks of 2^14 items, 16 chunks at a time, and passes each window on in
// order: the bytes are a serial loop's, whatever the thread count, and the memory is a window's
// (16 buffers reserved at 2^14 items of the first call's size, about 17 MB for an OBJ's vertex
// lines), not the file's. The chunk buffers are reused.
class OrderedText {
 public:
  explicit OrderedText(std::function<void(std::string_view)> sink) : sink_(std::move(sink)) {}
  OrderedText& operator<<(std::string_view s) {
    sink_(s);
    return *this;
  }
  template <class F>
  void items(std::size_t n, std::size_t bytes_per_item, F&& item) {
    constexpr std::size_t chunk = std::size_t{1} << 14, window = 16;
    const std::size_t chunks = (n + chunk - 1) / chunk;
    for (std::size_t first = 0; first < chunks; first += window) {
      const std::size_t count = std::min(window, chunks - first);
      while (parts_.size() < count) parts_.emplace_back(chunk * bytes_per_item);
      tbb::parallel_for(std::size_t{0}, count, [&](std::size_t k) {
        const std::size_t begin = (first + k) * chunk, end = std::min(n, begin + chunk);
        TextBuffer& b = parts_[k];
        b.str().clear();
        for (std::size_t i = begin; i < end; ++i) item(b, i);
      });
      for (std::size_t k = 0; k < count; ++k) sink_(parts_[k].str());
    }
  }

 private:
  std::function<void(std::string_view)> sink_;
  std::vector<TextBuffer> parts_;
};

void append_vertices(OrderedText& out, const TriangleMesh& mesh, std::string_view prefix) {
  out.items(mesh.positions.size(), 64, [&](TextBuffer& b, std::size_t i) {
    const Vec3& p = mesh.positions[i];
    b << prefix << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  });
}

// "3 i j k" lines (OFF, ASCII PLY).
void append_faces(OrderedText& out, const TriangleMesh& mesh) {
  out.items(mesh.triangles.size(), 32, [&](TextBuffer& b, std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    b << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  });
}

// One texture index per distinct (vertex, uv), numbered from 1 in the order of each one's first
// corner, and those first corners in order. Adding 0.0 turns -0.0 into 0.0, the same UV.
struct TextureIndex {
  std::vector<long long> of_corner;
  std::vector<std::size_t> first_corners;
};

TextureIndex texture_index(const TriangleMesh& mesh, std::span<const Vec2> corner_uvs) {
  const std::size_t nc = corner_uvs.size(), nv = mesh.positions.size();
  auto vertex_of = [&](std::size_t c) {
    return static_cast<std::size_t>(mesh.triangles[c / 3][c % 3]);
  };
  // The uv's bits, -0.0 made 0.0: equal bits, the same texture coordinate.
  auto uv_bits = [&](std::size_t c) {
    return std::pair(std::bit_cast<std::uint64_t>(corner_uvs[c].x() + 0.0),
                     std::bit_cast<std::uint64_t>(corner_uvs[c].y() + 0.0));
  };
  auto same_uv = [&](std::size_t a, std::size_t b) { return uv_bits(a) == uv_bits(b); };
  // The corners of each vertex, in increasing order.
  std::vector<std::size_t> start(nv + 1, 0), corners(nc);
  for (std::size_t c = 0; c < nc; ++c) ++start[vertex_of(c) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < nc; ++c) corners[fill[vertex_of(c)]++] = c;
  }
  // rep[c]: the first corner of c's vertex with c's uv. Pairwise among a few corners; by sorting
  // at a vertex of high valence.
  std::vector<std::size_t> rep(nc);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, nv, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::size_t> sorted;
        for (std::size_t v = r.begin(); v != r.end(); ++v) {
          const auto b = corners.begin() + static_cast<std::ptrdiff_t>(start[v]);
          const auto e = corners.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
          if (e - b <= 32) {
            for (auto i = b; i != e; ++i) {
              rep[*i] = *i;
              for (auto j = b; j != i; ++j)
                if (same_uv(*i, *j)) {
                  rep[*i] = rep[*j];
                  break;
                }
            }
            continue;
          }
          sorted.assign(b, e);
          auto key = [&](std::size_t c) { return std::pair(uv_bits(c), c); };
          std::sort(sorted.begin(), sorted.end(),
                    [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
          for (std::size_t k = 0; k < sorted.size(); ++k)
            rep[sorted[k]] =
                k > 0 && same_uv(sorted[k], sorted[k - 1]) ? rep[sorted[k - 1]] : sorted[k];
        }
      });
  TextureIndex t;
  t.of_corner.resize(nc);
  long long next = 1;
  for (std::size_t c = 0; c < nc; ++c) {
    if (rep[c] == c) {
      t.of_corner[c] = next++;
      t.first_corners.push_back(c);
    } else {
      t.of_corner[c] = t.of_corner[rep[c]];  // rep[c] < c
    }
  }
  return t;
}

void format_obj(OrderedText& out, const TriangleMesh& mesh, std::span<const Vec2> corner_uvs) {
  out << "# written by Ricci\n";
  append_vertices(out, mesh, "v ");
  if (corner_uvs.empty()) {
    out.items(mesh.triangles.size(), 32, [&](TextBuffer& b, std::size_t f) {
      const Triangle& t = mesh.triangles[f];
      b << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
    });
    return;
  }
  // One `vt` per distinct (vertex, uv): corners sharing both share the line, so a seam shows
  // as a vertex with several `vt`.
  const TextureIndex tex = texture_index(mesh, corner_uvs);
  out.items(tex.first_corners.size(), 48, [&](TextBuffer& b, std::size_t i) {
    const Vec2& uv = corner_uvs[tex.first_corners[i]];
    b << "vt " << uv.x() << ' ' << uv.y() << '\n';
  });
  out.items(mesh.triangles.size(), 48, [&](TextBuffer& b, std::size_t f) {
    b << 'f';
    for (std::size_t k = 0; k < 3; ++k)
      b << ' ' << mesh.triangles[f][k] + 1 << '/' << tex.of_corner[3 * f + k];
    b << '\n';
  });
}

void format_off(OrderedText& out, const TriangleMesh& mesh) {
  out << fmt::format("OFF\n{} {} 0\n", mesh.positions.size(), mesh.triangles.size());
  append_vertices(out, mesh, "");
  append_faces(out, mesh);
}

std::string ply_header(const TriangleMesh& mesh, bool binary) {
  return fmt::format(
      "ply\nformat {} 1.0\ncomment written by Ricci\nelement vertex {}\nproperty double x\n"
      "property double y\nproperty double z\nelement face {}\n"
      "property list uchar int vertex_indices\nend_header\n",
      binary ? "binary_little_endian" : "ascii", mesh.positions.size(), mesh.triangles.size());
}

void format_ply_ascii(OrderedText& out, const TriangleMesh& mesh) {
  out << ply_header(mesh, /*binary=*/false);
  append_vertices(out, mesh, "");
  append_faces(out, mesh);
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

void format_ply_binary(OrderedText& out, const TriangleMesh& mesh) {
  out << ply_header(mesh, /*binary=*/true);
  auto bytes = [](TextBuffer& b, auto... values) {
    char buffer[32], *p = buffer;
    ((p = store_little_endian(p, values)), ...);
    b << std::string_view(buffer, static_cast<std::size_t>(p - buffer));
  };
  out.items(mesh.positions.size(), 24, [&](TextBuffer& b, std::size_t i) {
    const Vec3& v = mesh.positions[i];
    bytes(b, v.x(), v.y(), v.z());
  });
  out.items(mesh.triangles.size(), 13, [&](TextBuffer& b, std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    bytes(b, std::uint8_t{3}, std::int32_t{t[0]}, std::int32_t{t[1]}, std::int32_t{t[2]});
  });
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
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
  AtomicFile file(path);
  OrderedText out([&file](std::string_view bytes) { file.write(bytes); });
  switch (format) {
    case MeshFormat::obj:
      format_obj(out, mesh, options.corner_uvs);
      break;
    case MeshFormat::off:
      format_off(out, mesh);
      break;
    case MeshFormat::ply:
      if (options.binary)
        format_ply_binary(out, mesh);
      else
        format_ply_ascii(out, mesh);
      break;
    case MeshFormat::stl:
      break;
  }
  file.commit();
}

}  // namespace ricci
