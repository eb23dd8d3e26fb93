// STL, binary and ASCII. STL stores every triangle with its own three corners; corners with
// exactly equal coordinates are welded into one vertex, numbered in order of first appearance.
#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace {

using io_detail::BinaryCursor;
using io_detail::TextCursor;

// Open-addressing hash set of vertex indices keyed on the exact coordinate bits: a generic
// unordered_map costs several times more per corner, and STL files are corner soups by design.
class Welder {
 public:
  Welder(std::vector<Vec3>& positions, std::size_t max_corners) : positions_(positions) {
    std::size_t capacity = 16;
    while (capacity < 2 * max_corners) capacity *= 2;
    slots_.assign(capacity, -1);
    mask_ = capacity - 1;
  }

  int add(Vec3 p) {
    // -0.0 and 0.0 are the same point but have different bits.
    for (int k = 0; k < 3; ++k) p[k] += 0.0;
    std::size_t slot = hash(p) & mask_;
    while (slots_[slot] >= 0) {
      const Vec3& q = positions_[static_cast<std::size_t>(slots_[slot])];
      if (q.x() == p.x() && q.y() == p.y() && q.z() == p.z()) return slots_[slot];
      slot = (slot + 1) & mask_;
    }
    const int index = static_cast<int>(positions_.size());
    slots_[slot] = index;
    positions_.push_back(p);
    return index;
  }

 private:
  static std::size_t hash(const Vec3& p) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int k = 0; k < 3; ++k) {
      h ^= std::bit_cast<std::uint64_t>(p[k]);
      h *= 0xff51afd7ed558ccdULL;
      h ^= h >> 33;
    }
    return static_cast<std::size_t>(h);
  }

  std::vector<Vec3>& positions_;
  std::vector<int> slots_;
  std::size_t mask_ = 0;
};

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

void read_binary(std::span<const char> data, std::string_view name, std::uint32_t count,
                 ReadResult& result) {
  std::vector<Triangle>& triangles = result.mesh.triangles;
  triangles.reserve(count);
  Welder welder(result.mesh.positions, 3 * static_cast<std::size_t>(count));
  BinaryCursor cursor(data, 84, name, /*big_endian=*/false);
  for (std::uint32_t f = 0; f < count; ++f) {
    cursor.skip(12);  // the normal, recomputed by whoever needs it
    Triangle t;
    for (int c = 0; c < 3; ++c) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = static_cast<double>(cursor.read<float>());
      if (!io_detail::is_finite(p)) {
        cursor.fail(fmt::format("corner {} of facet {} has a non-finite coordinate ({}, {}, {})", c,
                                f, p.x(), p.y(), p.z()));
      }
      t[static_cast<std::size_t>(c)] = welder.add(p);
    }
    cursor.skip(2);  // attribute byte count
    triangles.push_back(t);
  }
  result.input_faces = count;
}

void expect(TextCursor& cursor, std::string_view keyword, std::size_t facet) {
  const std::string_view token = cursor.next_token();
  if (!iequals(token, keyword)) {
    cursor.fail(token.empty()
                    ? fmt::format("file ends inside facet {}, expected '{}'", facet, keyword)
                    : fmt::format("facet {}: expected '{}', found {}", facet, keyword,
                                  io_detail::quoted(token)));
  }
}

void read_ascii(std::span<const char> text, std::string_view name, ReadResult& result) {
  TextCursor cursor(text, name, /*hash_comments=*/false);
  cursor.next_token();  // "solid", checked by the caller
  cursor.skip_line();   // the solid's name
  // A facet takes at least ~100 bytes; this bounds the welder's table by the file size.
  Welder welder(result.mesh.positions, 3 * (text.size() / 64 + 1));
  std::vector<Triangle>& triangles = result.mesh.triangles;
  for (;;) {
    const std::string_view token = cursor.next_token();
    if (token.empty()) cursor.fail("file ends without 'endsolid'");
    if (iequals(token, "endsolid")) {
      cursor.skip_line();
      // Some files hold several solids one after another.
      const std::string_view next = cursor.next_token();
      if (next.empty()) break;
      if (!iequals(next, "solid")) {
        cursor.fail(
            fmt::format("expected 'solid' or the end of the file after 'endsolid', found {}",
                        io_detail::quoted(next)));
      }
      cursor.skip_line();
      continue;
    }
    const std::size_t f = triangles.size();
    if (!iequals(token, "facet")) {
      cursor.fail(
          fmt::format("expected 'facet' or 'endsolid', found {}", io_detail::quoted(token)));
    }
    expect(cursor, "normal", f);
    for (int k = 0; k < 3; ++k) {
      cursor.read_double([&] { return fmt::format("normal component {} of facet {}", k, f); });
    }
    expect(cursor, "outer", f);
    expect(cursor, "loop", f);
    Triangle t;
    for (int c = 0; c < 3; ++c) {
      expect(cursor, "vertex", f);
      Vec3 p;
      for (int k = 0; k < 3; ++k) {
        p[k] = cursor.read_double(
            [&] { return fmt::format("coordinate {} of corner {} of facet {}", "xyz"[k], c, f); });
      }
      if (!io_detail::is_finite(p)) {
        cursor.fail(fmt::format("corner {} of facet {} has a non-finite coordinate ({}, {}, {})", c,
                                f, p.x(), p.y(), p.z()));
      }
      t[static_cast<std::size_t>(c)] = welder.add(p);
    }
    expect(cursor, "endloop", f);
    expect(cursor, "endfacet", f);
    triangles.push_back(t);
  }
  result.input_faces = triangles.size();
}

}  // namespace

ReadResult read_stl(std::span<const char> data, std::string_view name) {
  ReadResult result;
  result.format = MeshFormat::stl;
  // A binary file's 80-byte header may itself start with "solid", so the size rule comes first.
  std::uint64_t count = 0;
  std::uint64_t expected_size = 0;
  if (data.size() >= 84) {
    count = BinaryCursor(data, 80, name, /*big_endian=*/false).read<std::uint32_t>();
    expected_size = 84 + 50 * count;
  }
  if (data.size() >= 84 && data.size() == expected_size) {
    read_binary(data, name, static_cast<std::uint32_t>(count), result);
  } else {
    const std::span<const char> text = io_detail::strip_bom(data);
    TextCursor probe(text, name, /*hash_comments=*/false);
    // A NUL byte marks a binary file whose header happens to begin with "solid".
    const bool has_nul = std::memchr(data.data(), 0, data.size()) != nullptr;
    if (!iequals(probe.next_token(), "solid") || has_nul) {
      io_detail::fail(
          name,
          data.size() >= 84
              ? fmt::format("neither binary STL (the header says {} triangles, which need "
                            "{} bytes, but the file has {}) nor ASCII STL ({})",
                            count, expected_size, data.size(),
                            has_nul ? "it contains NUL bytes" : "it does not begin with 'solid'")
              : fmt::format("neither binary STL (only {} bytes, less than the 84-byte "
                            "header) nor ASCII STL (it does not begin with 'solid')",
                            data.size()));
    }
    read_ascii(text, name, result);
  }
  if (const std::size_t corners = 3 * result.mesh.triangles.size(); corners > 0) {
    result.notes.push_back(
        fmt::format("welded {} corners into {} vertices", corners, result.mesh.positions.size()));
  }
  io_detail::FanTriangulator no_polygons(result.mesh.triangles);
  io_detail::finish(result, no_polygons, name);
  return result;
}

}  // namespace ricci
