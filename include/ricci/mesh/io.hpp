// Mesh file input and output: OBJ, OFF (ASCII and binary), PLY (ASCII, binary little and big
// endian; faces as index lists or triangle strips), STL (ASCII and binary, read only).
//
// Readers never trust the file: every count is checked against the bytes that are there before
// anything is allocated (so memory stays O(file size)), every index against the vertex count, every
// coordinate for NaN/Inf, and every token for garbage. A malformed file throws ricci::IOError whose
// message names the file, the line (text formats) or byte offset (binary formats) and the defect.
// Polygons with more than three vertices are fan-triangulated from their first vertex (exact for
// convex polygons) and the result says how many were. STL corners are welded on exactly equal
// coordinates. Vertex order is the file's order (0-based), so indices on the command line and in
// output files refer to the input.
//
// Writers write to a temporary file beside the target and rename it into place, so a failure never
// leaves a half-written file. Text formats print doubles in the shortest form that reads back to
// the same bits; binary PLY stores doubles. Both round-trip positions exactly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

enum class MeshFormat { obj, off, ply, stl };
const char* to_string(MeshFormat format);

// The format from the file extension (case-insensitive); throws FormatError for an unknown one.
MeshFormat format_from_extension(const std::filesystem::path& path);

struct ReadResult {
  TriangleMesh mesh;
  MeshFormat format = MeshFormat::obj;
  std::size_t input_faces = 0;           // faces as stored: a polygon or a strip counts once
  std::size_t polygons_triangulated = 0; // faces with more than three vertices, fan-split
  std::vector<std::string> notes;        // what the reader did beyond reading, for the user
};

// Reads `path`, choosing the reader from the extension. Throws IOError.
ReadResult read_mesh(const std::filesystem::path& path);

// Parses `data` as the given format; `name` is used in error messages (the file name). These are
// what read_mesh calls after loading the file, and what the fuzz targets call.
ReadResult read_obj(std::span<const char> data, std::string_view name);
ReadResult read_off(std::span<const char> data, std::string_view name);
ReadResult read_ply(std::span<const char> data, std::string_view name);
ReadResult read_stl(std::span<const char> data, std::string_view name);
ReadResult read_mesh_data(std::span<const char> data, MeshFormat format, std::string_view name);

struct WriteOptions {
  bool binary = true;  // PLY: binary little endian (doubles) if true, else ASCII. OFF/OBJ: ASCII.
  // OBJ only: per-corner texture coordinates, 3 per face in face order (size 3 * faces), written
  // as `vt` lines and `f v/vt` references. Corners of one vertex with equal UVs share a `vt`;
  // a seam shows as corners of one vertex with different `vt`. Empty: no `vt`.
  std::span<const Vec2> corner_uvs;
};

// The format write_mesh would use for `path`; throws FormatError for an extension it cannot
// write. Lets a caller refuse a bad output name before doing any work.
// The per-corner texture coordinates of an OBJ written with WriteOptions::corner_uvs (`ricci
// map -o`, triangles `f v/vt v/vt v/vt`), 3 per face in face order, checked against `mesh`'s
// faces. Throws IOError if it cannot be opened, FormatError naming the line and face for a
// missing or undefined `vt`, a non-triangle, or faces that are not mesh's.
std::vector<Vec2> read_corner_uvs(const std::filesystem::path& path, const TriangleMesh& mesh);

// Writes bytes to a temporary file beside path and renames it over path, so readers never see a
// partial file. Throws IOError naming the path and the failing step.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

MeshFormat writable_format(const std::filesystem::path& path);

// Writes `mesh` to `path` in the format of its extension (obj, off, ply). Throws IOError
// (InvalidInput for NaN/Inf coordinates or UVs, out-of-range indices, or a wrong UV count),
// and leaves no file behind on failure.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                const WriteOptions& options = {});

}  // namespace ricci
