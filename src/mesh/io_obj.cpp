// Wavefront OBJ: only `v` and `f` carry the mesh; the other statements of the format (texture
// coordinates, normals, groups, materials, free-form geometry) are skipped.
#include <fmt/format.h>

#include <charconv>
#include <sstream>
#include <fstream>
#include <cmath>
#include <limits>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace {

using io_detail::NumberStatus;
using io_detail::TextCursor;

bool is_ignored_keyword(std::string_view keyword) {
  return keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "g" ||
         keyword == "o" || keyword == "s" || keyword == "usemtl" || keyword == "mtllib" ||
         keyword == "l" || keyword == "p";
}

// The vertex part of a face token `v`, `v/vt`, `v//vn` or `v/vt/vn`; the texture and normal
// references are not needed, but they must still be integers, so garbage does not pass.
long long parse_face_vertex(std::string_view token, const TextCursor& cursor) {
  long long index = 0;
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, index);
  if (ec == std::errc::result_out_of_range) {
    cursor.fail(fmt::format("face has index {} which is out of range", io_detail::quoted(token)));
  }
  bool valid = ec == std::errc() && (ptr == last || *ptr == '/');
  for (const char* c = ptr; valid && c != last; ++c) {
    valid = *c == '/' || *c == '-' || (*c >= '0' && *c <= '9');
  }
  if (!valid) {
    cursor.fail(fmt::format("face vertex {} is not an index (v, v/vt, v//vn or v/vt/vn)",
                            io_detail::quoted(token)));
  }
  return index;
}

}  // namespace

ReadResult read_obj(std::span<const char> data, std::string_view name) {
  ReadResult result;
  result.format = MeshFormat::obj;
  std::vector<Vec3>& positions = result.mesh.positions;
  io_detail::FanTriangulator fans(result.mesh.triangles);
  TextCursor cursor(io_detail::strip_bom(data), name, /*hash_comments=*/true);

  // OBJ references vertices defined before the face; a positive index beyond them is accepted if
  // the vertex comes later in the file, so only the largest one is checked at the end.
  long long max_index = 0;
  std::size_t max_index_line = 0;
  std::size_t unknown_lines = 0;
  std::string first_unknown;

  for (std::string_view keyword = cursor.next_token(); !keyword.empty();
       keyword = cursor.next_token()) {
    if (keyword == "v") {
      Vec3 p;
      for (int k = 0; k < 3; ++k) {
        const std::string_view token = cursor.next_token_in_line();
        if (token.empty()) {
          cursor.fail(
              fmt::format("vertex {} has {} coordinates, needs 3", positions.size() + 1, k));
        }
        const NumberStatus status = io_detail::parse_double(token, p[k]);
        if (status == NumberStatus::out_of_range) {
          cursor.fail(fmt::format("vertex {} has coordinate {} out of the range of a double",
                                  positions.size() + 1, io_detail::quoted(token)));
        }
        if (status != NumberStatus::ok) {
          cursor.fail(fmt::format("vertex {} has a coordinate that is not a number: {}",
                                  positions.size() + 1, io_detail::quoted(token)));
        }
      }
      if (!io_detail::is_finite(p)) {
        cursor.fail(fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})",
                                positions.size() + 1, p.x(), p.y(), p.z()));
      }
      positions.push_back(p);
    } else if (keyword == "f") {
      const auto defined = static_cast<long long>(positions.size());
      fans.begin_polygon();
      std::size_t count = 0;
      for (std::string_view token = cursor.next_token_in_line(); !token.empty();
           token = cursor.next_token_in_line(), ++count) {
        long long index = parse_face_vertex(token, cursor);
        if (index == 0) cursor.fail("face has index 0 (OBJ indices start at 1)");
        if (index < 0) {
          if (index < -defined) {
            cursor.fail(fmt::format("face has relative index {} but only {} vertices precede it",
                                    index, defined));
          }
          index += defined;
        } else {
          if (index > std::numeric_limits<int>::max()) {
            cursor.fail(fmt::format("face has index {} which is out of range", index));
          }
          if (index > max_index) {
            max_index = index;
            max_index_line = cursor.line();
          }
          index -= 1;
        }
        fans.add_vertex(static_cast<int>(index));
      }
      if (count < 3) cursor.fail(fmt::format("face has {} vertices, needs at least 3", count));
      fans.end_polygon();
      ++result.input_faces;
    } else if (!is_ignored_keyword(keyword)) {
      if (unknown_lines++ == 0) first_unknown = io_detail::quoted(keyword);
    }
    cursor.skip_line();
  }

  if (max_index > static_cast<long long>(positions.size())) {
    io_detail::fail_at_line(
        name, max_index_line,
        fmt::format("face has index {} but the file has {} vertices", max_index, positions.size()));
  }
  if (unknown_lines > 0 && result.mesh.triangles.empty()) {
    io_detail::fail(name, fmt::format("no faces (and {} lines with unknown keywords, first: {}; "
                                      "is this an OBJ file?)",
                                      unknown_lines, first_unknown));
  }
  if (unknown_lines > 0) {
    result.notes.push_back(fmt::format("ignored {} lines with unknown keywords (first: {})",
                                       unknown_lines, first_unknown));
  }
  io_detail::finish(result, fans, name);
  return result;
}

std::vector<Vec2> read_corner_uvs(const std::filesystem::path& path, const TriangleMesh& mesh) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IOError(fmt::format("{}: cannot open", path.string()));
  std::vector<Vec2> vt, corners;
  std::string line;
  std::size_t line_no = 0, face = 0;
  auto fail = [&](const std::string& what) {
    throw FormatError(fmt::format("{}:{}: {}", path.string(), line_no, what));
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "vt") {
      double u = 0, v = 0;
      if (!(ss >> u >> v) || !std::isfinite(u) || !std::isfinite(v)) fail("a texture coordinate needs two finite numbers");
      vt.emplace_back(u, v);
    } else if (key == "f") {
      if (face >= mesh.triangles.size()) fail(fmt::format("more faces than the mesh's {}", mesh.triangles.size()));
      for (int k = 0; k < 3; ++k) {
        std::string token;
        if (!(ss >> token)) fail(fmt::format("face {} has fewer than 3 corners", face));
        const auto slash = token.find('/');
        if (slash == std::string::npos) fail(fmt::format("face {} has no texture coordinates (v/vt)", face));
        long long v = 0, t = 0;
        const char* b = token.data();
        const auto r1 = std::from_chars(b, b + slash, v);
        const auto end = token.find('/', slash + 1);
        const auto r2 = std::from_chars(b + slash + 1, b + (end == std::string::npos ? token.size() : end), t);
        if (r1.ec != std::errc() || r2.ec != std::errc() || t < 1 || t > static_cast<long long>(vt.size()))
          fail(fmt::format("face {} corner {}: '{}' is no v/vt pair of defined indices", face, k, token));
        if (v - 1 != mesh.triangles[face][static_cast<std::size_t>(k)])
          fail(fmt::format("face {} corner {} is vertex {}, the mesh's is {}: not the same mesh", face, k, v - 1,
                           mesh.triangles[face][static_cast<std::size_t>(k)]));
        corners.push_back(vt[static_cast<std::size_t>(t - 1)]);
      }
      std::string extra;
      if (ss >> extra) fail(fmt::format("face {} is not a triangle", face));
      ++face;
    }
  }
  if (face != mesh.triangles.size())
    throw FormatError(fmt::format("{}: {} faces, the mesh has {}", path.string(), face, mesh.triangles.size()));
  return corners;
}

}  // namespace ricci
