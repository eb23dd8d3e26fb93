// Geomview OFF, ASCII and binary. The header keyword is [ST][C][N]OFF; the letters announce extra
// per-vertex values (texture coordinates, colour, normal) after x y z, which are skipped. The
// 4-dimensional and n-dimensional variants are refused.
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <optional>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace {

using io_detail::BinaryCursor;
using io_detail::FanTriangulator;
using io_detail::TextCursor;

struct OffKeyword {
  bool valid = false;
  bool extra_vertex_values = false;
  std::string refusal;  // set for a recognised but unsupported variant
};

OffKeyword parse_keyword(std::string_view keyword) {
  OffKeyword result;
  std::string_view rest = keyword;
  for (std::string_view prefix : {"ST", "C", "N"}) {
    if (rest.starts_with(prefix)) {
      rest.remove_prefix(prefix.size());
      result.extra_vertex_values = true;
    }
  }
  if (rest.starts_with("4") || rest.starts_with("n")) {
    if (rest.ends_with("OFF")) {
      result.refusal = fmt::format(
          "{} (4-dimensional or n-dimensional OFF) is not supported, only 3-dimensional OFF",
          io_detail::quoted(keyword));
    }
    return result;
  }
  result.valid = rest == "OFF";
  return result;
}

void read_ascii(TextCursor& cursor, bool extra_vertex_values, ReadResult& result,
                FanTriangulator& fans) {
  const long long nv = cursor.read_int("vertex count");
  const long long nf = cursor.read_int("face count");
  // The edge count is required by the specification but unused, and some writers leave it out.
  if (const std::string_view edges = cursor.next_token_in_line(); !edges.empty()) {
    long long ne = 0;
    if (io_detail::parse_int(edges, ne) != io_detail::NumberStatus::ok) {
      cursor.fail(fmt::format("edge count is not an integer: {}", io_detail::quoted(edges)));
    }
  }
  if (nv < 0 || nf < 0) cursor.fail(fmt::format("negative count ({} vertices, {} faces)", nv, nf));
  // Reserve only what the bytes left can hold (every value takes at least one character and a
  // separator), so a truncated file or an absurd count fails where the data runs out and memory
  // stays bounded by the file size.
  const std::size_t remaining = cursor.remaining();
  std::vector<Vec3>& positions = result.mesh.positions;
  positions.reserve(std::min(static_cast<std::size_t>(nv), remaining / 6 + 1));
  for (long long i = 0; i < nv; ++i) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      p[k] = cursor.read_double(
          [&] { return fmt::format("coordinate {} of vertex {} of {}", "xyz"[k], i, nv); });
    }
    if (!io_detail::is_finite(p)) {
      cursor.fail(fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})", i, p.x(), p.y(),
                              p.z()));
    }
    positions.push_back(p);
    if (extra_vertex_values) cursor.skip_line();
  }

  result.mesh.triangles.reserve(std::min(static_cast<std::size_t>(nf), cursor.remaining() / 8 + 1));
  for (long long f = 0; f < nf; ++f) {
    const long long n =
        cursor.read_int([&] { return fmt::format("vertex count of face {} of {}", f, nf); });
    if (n < 3) cursor.fail(fmt::format("face {} has {} vertices, needs at least 3", f, n));
    if (static_cast<unsigned long long>(n) > cursor.remaining()) {
      cursor.fail(fmt::format("face {} claims {} vertices but only {} bytes remain", f, n,
                              cursor.remaining()));
    }
    fans.begin_polygon();
    for (long long k = 0; k < n; ++k) {
      const long long index =
          cursor.read_int([&] { return fmt::format("index {} of face {} of {}", k, f, nf); });
      if (index < 0 || index >= nv) {
        cursor.fail(fmt::format("face {} has index {} but the file has {} vertices", f, index, nv));
      }
      fans.add_vertex(static_cast<int>(index));
    }
    fans.end_polygon();
    cursor.skip_line();  // optional face colour
  }
  result.input_faces = static_cast<std::size_t>(nf);
}

struct FaceFailure {
  std::size_t offset = 0;
  std::string message;
  std::int32_t face = 0;  // faces read before the failure: how far this layout got
};

// Reads the binary faces with or without the colour count that the specification puts after
// each face's indices; returns the failure instead of throwing so the caller can try the other
// layout. On success `cursor` is left after the last face.
std::optional<FaceFailure> read_binary_faces(BinaryCursor& cursor, std::int32_t nv, std::int32_t nf,
                                             bool colour_count, FanTriangulator& fans) {
  for (std::int32_t f = 0; f < nf; ++f) {
    if (!cursor.has(4)) {
      return FaceFailure{cursor.offset(), fmt::format("file ends inside face {} of {}", f, nf), f};
    }
    const auto n = cursor.read<std::int32_t>();
    if (n < 3) {
      return FaceFailure{cursor.offset() - 4,
                         fmt::format("face {} has {} vertices, needs at least 3", f, n), f};
    }
    if (!cursor.has(4 * static_cast<std::size_t>(n))) {
      return FaceFailure{cursor.offset(), fmt::format("file ends inside face {} of {}", f, nf), f};
    }
    fans.begin_polygon();
    for (std::int32_t k = 0; k < n; ++k) {
      const auto index = cursor.read<std::int32_t>();
      if (index < 0 || index >= nv) {
        return FaceFailure{
            cursor.offset() - 4,
            fmt::format("face {} has index {} but the file has {} vertices", f, index, nv), f};
      }
      fans.add_vertex(index);
    }
    fans.end_polygon();
    if (colour_count) {
      if (!cursor.has(4)) {
        return FaceFailure{cursor.offset(), fmt::format("file ends inside face {} of {}", f, nf),
                           f};
      }
      const auto colours = cursor.read<std::int32_t>();
      if (colours < 0 || colours > 4) {
        return FaceFailure{cursor.offset() - 4,
                           fmt::format("face {} has {} colour components, at most 4", f, colours),
                           f};
      }
      if (!cursor.has(4 * static_cast<std::size_t>(colours))) {
        return FaceFailure{cursor.offset(), fmt::format("file ends inside face {} of {}", f, nf),
                           f};
      }
      cursor.skip(4 * static_cast<std::size_t>(colours));
    }
  }
  return std::nullopt;
}

void read_binary(std::span<const char> data, std::size_t offset, std::string_view name,
                 ReadResult& result, std::optional<FanTriangulator>& fans) {
  if (data.size() - offset < 12) {
    io_detail::fail_at_byte(name, data.size(), "file ends inside the counts of binary OFF");
  }
  // The specification says big-endian, but little-endian files exist (written with the host's
  // order); only one reading of the counts fits the file size in practice.
  const std::size_t remaining = data.size() - offset - 12;
  const auto counts = [&](bool big_endian) {
    BinaryCursor c(data, offset, name, big_endian);
    const auto nv = c.read<std::int32_t>();
    return std::pair{nv, c.read<std::int32_t>()};
  };
  // The bytes the counts need at least, or UINT64_MAX for negative counts.
  const auto needed = [&](bool big_endian) {
    const auto [nv, nf] = counts(big_endian);
    if (nv < 0 || nf < 0) return UINT64_MAX;
    return 12 * static_cast<std::uint64_t>(nv) + 16 * static_cast<std::uint64_t>(nf);
  };
  // When neither order fits (a truncated file) the closer one is the likelier; the reading then
  // fails where the data runs out.
  const bool big_endian = needed(true) <= remaining || needed(true) <= needed(false);
  if (!big_endian) {
    result.notes.push_back(
        "binary OFF is little-endian (the specification says big-endian; the byte order was "
        "chosen because its counts fit the file size)");
  }
  const auto [nv, nf] = counts(big_endian);
  if (nv < 0 || nf < 0) {
    io_detail::fail_at_byte(name, offset,
                            fmt::format("negative count ({} vertices, {} faces)", nv, nf));
  }

  // Reservations are bounded by the bytes there, not by the counts.
  BinaryCursor cursor(data, offset + 12, name, big_endian);
  std::vector<Vec3>& positions = result.mesh.positions;
  positions.reserve(std::min(static_cast<std::size_t>(nv), remaining / 12));
  for (std::int32_t i = 0; i < nv; ++i) {
    if (!cursor.has(12)) cursor.fail(fmt::format("file ends inside vertex {} of {}", i, nv));
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = static_cast<double>(cursor.read<float>());
    if (!io_detail::is_finite(p)) {
      io_detail::fail_at_byte(name, cursor.offset() - 12,
                              fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})", i,
                                          p.x(), p.y(), p.z()));
    }
    positions.push_back(p);
  }

  // Some writers leave out the per-face colour count; try the specification's layout first.
  const std::size_t faces_offset = cursor.offset();
  std::vector<Triangle>& triangles = result.mesh.triangles;
  std::optional<FaceFailure> failure;
  for (const bool colour_count : {true, false}) {
    triangles.clear();
    BinaryCursor faces(data, faces_offset, name, big_endian);
    triangles.reserve(std::min(static_cast<std::size_t>(nf), faces.remaining() / 16));
    fans.emplace(triangles);
    std::optional<FaceFailure> attempt = read_binary_faces(faces, nv, nf, colour_count, *fans);
    if (!attempt && faces.remaining() == 0) {
      if (!colour_count) {
        result.notes.push_back(
            "binary OFF faces have no colour count after their indices (not the specification's "
            "layout; chosen because it fits the file size)");
      }
      result.input_faces = static_cast<std::size_t>(nf);
      return;
    }
    if (!attempt) {
      attempt =
          FaceFailure{faces.offset(),
                      fmt::format("{} bytes after the last face of {}", faces.remaining(), nf), nf};
    }
    // The layout that made sense of more faces is the likelier one to report.
    if (!failure || attempt->face > failure->face) failure = std::move(attempt);
  }
  io_detail::fail_at_byte(name, failure->offset, failure->message);
}

}  // namespace

ReadResult read_off(std::span<const char> data, std::string_view name) {
  ReadResult result;
  result.format = MeshFormat::off;
  const std::span<const char> text = io_detail::strip_bom(data);
  TextCursor cursor(text, name, /*hash_comments=*/true);

  const std::string_view keyword = cursor.next_token();
  const OffKeyword header = parse_keyword(keyword);
  if (!header.refusal.empty()) cursor.fail(header.refusal);
  if (!header.valid) {
    cursor.fail(keyword.empty() ? std::string("empty file, expected the OFF header")
                                : fmt::format("expected the OFF header keyword, found {}",
                                              io_detail::quoted(keyword)));
  }

  TextCursor after_keyword = cursor;
  const bool binary = cursor.next_token_in_line() == "BINARY";
  if (!binary) cursor = after_keyword;

  std::optional<FanTriangulator> fans;
  if (binary) {
    if (header.extra_vertex_values) {
      cursor.fail(
          fmt::format("binary {} is not supported, only binary OFF without extra vertex "
                      "values",
                      io_detail::quoted(keyword)));
    }
    cursor.skip_line();
    const std::size_t offset =
        static_cast<std::size_t>(text.data() - data.data()) + cursor.offset();
    read_binary(data, offset, name, result, fans);
  } else {
    fans.emplace(result.mesh.triangles);
    read_ascii(cursor, header.extra_vertex_values, result, *fans);
    if (header.extra_vertex_values) {
      result.notes.push_back(fmt::format("ignored the extra per-vertex values of {}", keyword));
    }
  }
  io_detail::finish(result, *fans, name);
  return result;
}

}  // namespace ricci
