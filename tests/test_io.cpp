// Mesh readers and writers: hand-written fixtures (tests/data/io) with exact expected contents,
// binary variants generated here byte by byte, bit-exact round trips through every writer, and
// every mesh of ../shared/meshes against the counts in its INDEX.tsv.
#include <gtest/gtest.h>

#include "fixtures.hpp"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

namespace fs = std::filesystem;

std::span<const char> bytes(const std::string& s) {
  return {s.data(), s.size()};
}

std::vector<Triangle> triangles(std::initializer_list<Triangle> list) {
  return list;
}

void expect_position(const ReadResult& r, int v, double x, double y, double z) {
  ASSERT_LT(v, r.mesh.num_vertices());
  EXPECT_EQ(r.mesh.positions[static_cast<std::size_t>(v)], Vec3(x, y, z)) << "vertex " << v;
}

bool has_note(const ReadResult& r, std::string_view fragment) {
  for (const std::string& note : r.notes) {
    if (note.find(fragment) != std::string::npos) return true;
  }
  return false;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Appends `value` in the given byte order.
template <typename T>
void put(std::string& out, T value, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

// A fresh empty directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("ricci_test_io_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename());
    return names;
  }

 private:
  fs::path path_;
};

TriangleMesh tetrahedron() {
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

// --- OBJ -------------------------------------------------------------------------------------

TEST(ReadObj, QuadsWithTextureNormalAndRelativeIndicesAndCrlf) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "cube_quads_crlf.obj");
  EXPECT_EQ(r.format, MeshFormat::obj);
  ASSERT_EQ(r.mesh.num_vertices(), 8);
  EXPECT_EQ(r.input_faces, 6u);
  EXPECT_EQ(r.polygons_triangulated, 6u);
  expect_position(r, 0, 0, 0, 0);
  expect_position(r, 6, 1, 1, 1);
  expect_position(r, 7, 0, 1, 1);  // the w component is ignored
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 3, 2},
                                         {0, 2, 1},
                                         {4, 5, 6},
                                         {4, 6, 7},
                                         {0, 1, 5},
                                         {0, 5, 4},
                                         {1, 2, 6},
                                         {1, 6, 5},
                                         {2, 3, 7},
                                         {2, 7, 6},
                                         {0, 4, 7},
                                         {0, 7, 3}}));
  EXPECT_TRUE(has_note(r, "fan-triangulated 6 polygons (4-gons: 6)"));
  EXPECT_TRUE(has_note(r, "1 lines with unknown keywords (first: 'cstype')"));
}

TEST(ReadObj, MixedPolygonSizesAreCountedBySize) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\nv 0.5 2 0\n"
      "f 1 2 3\nf 1 2 3 4\nf 1 2 3 6 4 5\nf 4 5 1 2\n";
  const ReadResult r = read_obj(bytes(text), "mixed.obj");
  EXPECT_EQ(r.input_faces, 4u);
  EXPECT_EQ(r.polygons_triangulated, 3u);
  EXPECT_EQ(r.mesh.num_faces(), 1 + 2 + 4 + 2);
  EXPECT_TRUE(has_note(r, "fan-triangulated 3 polygons (4-gons: 2, 6-gons: 1)"));
  EXPECT_EQ(r.mesh.triangles[3], (Triangle{0, 1, 2}));
  EXPECT_EQ(r.mesh.triangles[6], (Triangle{0, 3, 4}));
}

TEST(ReadObj, ParsesNumbersExactly) {
  const std::string text =
      "v 0.1 -2.5e-3 +7\nv 1e-300 4.9406564584124654e-324 1.7976931348623157e308\nv 3 2 1\n"
      "f 1 2 3\n";
  const ReadResult r = read_obj(bytes(text), "exact.obj");
  expect_position(r, 0, 0.1, -2.5e-3, 7);
  expect_position(r, 1, 1e-300, 4.9406564584124654e-324, 1.7976931348623157e308);
}

TEST(ReadObj, ErrorsNameFileLineAndDefect) {
  const auto message = [](const std::string& text) {
    try {
      read_obj(bytes(text), "face.obj");
    } catch (const IOError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 5000\n"),
            "face.obj:5: face has index 5000 but the file has 3 vertices");
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
            "face.obj:4: face has index 0 (OBJ indices start at 1)");
  EXPECT_EQ(message("v 0 0 0\nv 1 2\n"), "face.obj:2: vertex 2 has 2 coordinates, needs 3");
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nf 1 2\n"),
            "face.obj:3: face has 2 vertices, needs at least 3");
  EXPECT_EQ(message("# nothing\n"), "face.obj: no faces");
  EXPECT_EQ(message("v 0 0 0\nf 1 -9223372036854775808 1\n"),
            "face.obj:2: face has relative index -9223372036854775808 but only 1 vertices precede "
            "it");
}

TEST(ReadObj, ForwardReferencedVerticesAreAccepted) {
  const ReadResult r =
      read_obj(bytes(std::string("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")), "f.obj");
  EXPECT_EQ(r.mesh.num_vertices(), 3);
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 1, 2}}));
}

// --- OFF -------------------------------------------------------------------------------------

TEST(ReadOff, AsciiWithCommentsCountsOnHeaderLineAndFaceColours) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "pyramid_comments.off");
  EXPECT_EQ(r.format, MeshFormat::off);
  ASSERT_EQ(r.mesh.num_vertices(), 5);
  EXPECT_EQ(r.input_faces, 5u);
  EXPECT_EQ(r.polygons_triangulated, 1u);
  expect_position(r, 4, 0.5, 0.5, 1.25);
  EXPECT_EQ(r.mesh.triangles,
            triangles({{0, 3, 2}, {0, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}));
}

TEST(ReadOff, CoffSkipsVertexColours) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "tetra_coff.off");
  ASSERT_EQ(r.mesh.num_vertices(), 4);
  expect_position(r, 3, 0, 0, 1);
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}));
  EXPECT_TRUE(has_note(r, "COFF"));
}

std::string binary_off(const TriangleMesh& m, bool big_endian, bool colour_count) {
  std::string out = "OFF BINARY\n";
  put<std::int32_t>(out, m.num_vertices(), big_endian);
  put<std::int32_t>(out, m.num_faces(), big_endian);
  put<std::int32_t>(out, 0, big_endian);
  for (const Vec3& p : m.positions) {
    for (int k = 0; k < 3; ++k) put(out, static_cast<float>(p[k]), big_endian);
  }
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    put<std::int32_t>(out, 3, big_endian);
    for (const int v : m.triangles[f]) put<std::int32_t>(out, v, big_endian);
    if (colour_count) {
      // The first face carries an RGB colour, the others none.
      const std::int32_t colours = f == 0 ? 3 : 0;
      put<std::int32_t>(out, colours, big_endian);
      for (std::int32_t c = 0; c < colours; ++c) put(out, 0.5f, big_endian);
    }
  }
  return out;
}

TEST(ReadOff, BinaryBigEndianAsSpecified) {
  TriangleMesh m = tetrahedron();
  m.positions[1] = Vec3(0.25, -1.5, 3);
  const ReadResult r = read_off(bytes(binary_off(m, true, true)), "be.off");
  EXPECT_EQ(r.mesh.positions, m.positions);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  EXPECT_EQ(r.input_faces, 4u);
  EXPECT_FALSE(has_note(r, "little-endian"));
}

TEST(ReadOff, BinaryLittleEndianIsDetectedAndNoted) {
  const TriangleMesh m = tetrahedron();
  const ReadResult r = read_off(bytes(binary_off(m, false, true)), "le.off");
  EXPECT_EQ(r.mesh.positions, m.positions);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  EXPECT_TRUE(has_note(r, "little-endian"));
}

TEST(ReadOff, BinaryWithoutColourCountIsDetected) {
  const TriangleMesh m = tetrahedron();
  const ReadResult r = read_off(bytes(binary_off(m, false, false)), "amo_like.off");
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  EXPECT_TRUE(has_note(r, "no colour count"));
}

TEST(ReadOff, BinaryTruncationNamesTheByteAndFace) {
  const std::string data = binary_off(tetrahedron(), false, false);
  try {
    read_off(bytes(data.substr(0, data.size() - 6)), "amo.off");
    FAIL() << "no error";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("amo.off: byte "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("file ends inside face 3 of 4"), std::string::npos)
        << e.what();
  }
}

// --- PLY -------------------------------------------------------------------------------------

TEST(ReadPly, AsciiWithExtraPropertiesListsAndElements) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "tetra_extras.ply");
  EXPECT_EQ(r.format, MeshFormat::ply);
  ASSERT_EQ(r.mesh.num_vertices(), 4);
  expect_position(r, 0, 0, 0, 0);
  expect_position(r, 1, 1, 0, 0);
  expect_position(r, 2, 0, 1, -0.125);
  expect_position(r, 3, 0, 0, 1e-3);
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}));
  EXPECT_EQ(r.input_faces, 4u);
  EXPECT_TRUE(has_note(r, "skipped element 'material' (2 records)"));
}

// A PLY of `m` in the given encoding whose vertex records carry normals, colours and a list
// around x/y/z (x and y float, z double), with an `edge` element (with a list) between vertices
// and faces and a per-face scalar after the index list. Float coordinates are exact for `m`.
std::string rich_ply(const TriangleMesh& m, const std::string& format) {
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  std::string out = "ply\nformat " + format +
                    " 1.0\ncomment generated by test_io\nelement vertex " +
                    std::to_string(m.num_vertices()) +
                    "\nproperty float nx\nproperty float ny\nproperty float nz\n"
                    "property float x\nproperty uchar red\nproperty uchar green\n"
                    "property uchar blue\nproperty list uchar int16 tags\nproperty float y\n"
                    "property float64 z\nelement edge 2\nproperty int vertex1\n"
                    "property list ushort uint8 path\nelement face " +
                    std::to_string(m.num_faces()) +
                    "\nproperty list uint8 uint32 vertex_indices\nproperty float quality\n"
                    "end_header\n";
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3& p = m.positions[i];
    const auto tags = static_cast<std::uint8_t>(i % 3);
    if (ascii) {
      out += "0 0 1 " + std::to_string(static_cast<float>(p.x())) + " 255 128 0 " +
             std::to_string(tags);
      for (int t = 0; t < tags; ++t) out += " -7";
      char z[64];
      std::snprintf(z, sizeof z, " %.9g %.17g\n", static_cast<float>(p.y()), p.z());
      out += z;
    } else {
      for (int k = 0; k < 3; ++k) put(out, 0.5f, big);
      put(out, static_cast<float>(p.x()), big);
      out += "\xff\x80";
      out += '\0';
      put(out, tags, big);
      for (int t = 0; t < tags; ++t) put<std::int16_t>(out, -7, big);
      put(out, static_cast<float>(p.y()), big);
      put(out, p.z(), big);
    }
  }
  for (int e = 0; e < 2; ++e) {
    if (ascii) {
      out += "1 3 9 8 7\n";
    } else {
      put<std::int32_t>(out, 1, big);
      put<std::uint16_t>(out, 3, big);
      out += "\x09\x08\x07";
    }
  }
  for (const Triangle& t : m.triangles) {
    if (ascii) {
      out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
             " 0.5\n";
    } else {
      put<std::uint8_t>(out, 3, big);
      for (const int v : t) put<std::uint32_t>(out, static_cast<std::uint32_t>(v), big);
      put(out, 0.5f, big);
    }
  }
  return out;
}

TriangleMesh exact_float_mesh() {
  TriangleMesh m = tetrahedron();
  m.positions.push_back(Vec3(-0.75, 1024.5, 0.1));  // z is a double that no float equals
  m.triangles.push_back({3, 4, 1});
  return m;
}

TEST(ReadPly, AllThreeEncodingsWithExtrasGiveTheSameMesh) {
  const TriangleMesh m = exact_float_mesh();
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    const ReadResult r = read_ply(bytes(rich_ply(m, format)), "rich.ply");
    EXPECT_EQ(r.mesh.positions, m.positions);
    EXPECT_EQ(r.mesh.triangles, m.triangles);
    EXPECT_EQ(r.input_faces, m.triangles.size());
    EXPECT_TRUE(has_note(r, "skipped element 'edge' (2 records)"));
  }
}

TEST(ReadPly, BinaryTruncatedMidRecordNamesTheOffset) {
  const std::string data = rich_ply(exact_float_mesh(), "binary_little_endian");
  const std::string cut = data.substr(0, data.size() - 9);
  try {
    read_ply(bytes(cut), "cut.ply");
    FAIL() << "no error";
  } catch (const IOError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cut.ply: byte " + std::to_string(cut.size() - 7) + ": file ends inside face 4 of 5");
  }
}

TEST(ReadPly, TriangleStripsWithRestartsAndDegenerateJoins) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "strips.ply");
  ASSERT_EQ(r.mesh.num_vertices(), 8);
  // Strip 0 4 1 5 2 6 alternates orientation; -1 restarts with 2 6 3 7; the second record's
  // repeated 7 makes two degenerate triangles before 7 6 2.
  EXPECT_EQ(
      r.mesh.triangles,
      triangles({{0, 4, 1}, {1, 4, 5}, {1, 5, 2}, {2, 5, 6}, {2, 6, 3}, {3, 6, 7}, {7, 6, 2}}));
  EXPECT_EQ(r.input_faces, 7u);
  EXPECT_TRUE(has_note(r, "2 degenerate"));
}

TEST(ReadPly, PolygonsAreFanTriangulated) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_index\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n5 0 1 2 3 4\n";
  const ReadResult r = read_ply(bytes(text), "pentagon.ply");
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
  EXPECT_EQ(r.input_faces, 1u);
  EXPECT_EQ(r.polygons_triangulated, 1u);
}

// --- STL -------------------------------------------------------------------------------------

TEST(ReadStl, AsciiWeldsCornersIncludingNegativeZero) {
  const ReadResult r = read_mesh(test::data_dir() / "io" / "tetra_ascii.stl");
  EXPECT_EQ(r.format, MeshFormat::stl);
  ASSERT_EQ(r.mesh.num_vertices(), 4);
  EXPECT_EQ(r.input_faces, 4u);
  // First-appearance order: (0,0,0), (0,1,0), (1,0,0), (0,0,1).
  expect_position(r, 0, 0, 0, 0);
  expect_position(r, 1, 0, 1, 0);
  expect_position(r, 2, 1, 0, 0);
  expect_position(r, 3, 0, 0, 1);
  EXPECT_EQ(r.mesh.triangles, triangles({{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {2, 1, 3}}));
  EXPECT_TRUE(has_note(r, "welded 12 corners into 4 vertices"));
}

std::string binary_stl(const TriangleMesh& m, const std::string& header) {
  std::string out = header;
  out.resize(80, ' ');
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.num_faces()), false);
  for (const Triangle& t : m.triangles) {
    for (int k = 0; k < 3; ++k) put(out, 0.0f, false);
    for (const int v : t) {
      for (int k = 0; k < 3; ++k) {
        put(out, static_cast<float>(m.positions[static_cast<std::size_t>(v)][k]), false);
      }
    }
    put<std::uint16_t>(out, 0, false);
  }
  return out;
}

TEST(ReadStl, BinaryWeldsAndIsNotFooledByASolidHeader) {
  const TriangleMesh m = tetrahedron();
  for (const std::string header : {"binary tetrahedron", "solid tetrahedron (binary)"}) {
    SCOPED_TRACE(header);
    const ReadResult r = read_stl(bytes(binary_stl(m, header)), "tet.stl");
    EXPECT_EQ(r.mesh.num_vertices(), 4);
    EXPECT_EQ(r.input_faces, 4u);
    // The tetrahedron's faces list vertex 0 first and 2 before 1, so welding renumbers 1 <-> 2.
    EXPECT_EQ(r.mesh.triangles, triangles({{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {2, 1, 3}}));
    expect_position(r, 1, 0, 1, 0);
    EXPECT_TRUE(has_note(r, "welded 12 corners into 4 vertices"));
  }
}

// --- read_mesh ---------------------------------------------------------------------------------

TEST(ReadMesh, ExtensionIsCaseInsensitiveAndUnknownOnesAreListed) {
  EXPECT_EQ(format_from_extension("A/B.PLY"), MeshFormat::ply);
  EXPECT_EQ(format_from_extension("x.Obj"), MeshFormat::obj);
  EXPECT_EQ(format_from_extension("x.off"), MeshFormat::off);
  EXPECT_EQ(format_from_extension("x.sTl"), MeshFormat::stl);
  EXPECT_STREQ(to_string(MeshFormat::off), "off");
  try {
    read_mesh("mesh.xyz");
    FAIL() << "no error";
  } catch (const IOError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mesh.xyz"), std::string::npos);
    EXPECT_NE(what.find(".obj, .off, .ply, .stl"), std::string::npos);
  }
}

TEST(ReadMesh, MissingFileNamesPathAndReason) {
  try {
    read_mesh("/nonexistent/dir/bunny.obj");
    FAIL() << "no error";
  } catch (const IOError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/dir/bunny.obj"), std::string::npos);
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

// --- writers -----------------------------------------------------------------------------------

// Doubles of every magnitude, sign and subnormals, -0.0 included: only the shortest round-trip
// form (or binary) gets them all back bit for bit.
TriangleMesh awkward_mesh() {
  std::mt19937_64 random(12345);
  TriangleMesh m;
  m.positions = {Vec3(0.1, -0.0, 1.0 / 3.0), Vec3(5e-324, 1.7976931348623157e308, -2.5e-310),
                 Vec3(1e23, 123456789.125, -1e-5)};
  while (m.positions.size() < 200) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      double v;
      do {
        v = std::bit_cast<double>(random());
      } while (!std::isfinite(v));
      p[k] = v;
    }
    m.positions.push_back(p);
  }
  for (int i = 0; i + 2 < 200; ++i) m.triangles.push_back({i, i + 1, (i * 7 + 2) % 200});
  return m;
}

void expect_bit_exact(const TriangleMesh& expected, const TriangleMesh& actual) {
  ASSERT_EQ(actual.positions.size(), expected.positions.size());
  for (std::size_t i = 0; i < expected.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(actual.positions[i][k]),
                std::bit_cast<std::uint64_t>(expected.positions[i][k]))
          << "vertex " << i << " coordinate " << k << ": " << actual.positions[i][k] << " vs "
          << expected.positions[i][k];
    }
  }
  EXPECT_EQ(actual.triangles, expected.triangles);
}

TEST(WriteMesh, RoundTripsAreBitExactInEveryFormat) {
  TempDir dir;
  const TriangleMesh m = awkward_mesh();
  const std::vector<std::pair<std::string, bool>> cases = {
      {"m.obj", true}, {"m.off", true}, {"m_ascii.ply", false}, {"m_binary.ply", true}};
  for (const auto& [file, binary] : cases) {
    SCOPED_TRACE(file);
    WriteOptions options;
    options.binary = binary;
    write_mesh(dir.path() / file, m, options);
    const ReadResult r = read_mesh(dir.path() / file);
    expect_bit_exact(m, r.mesh);
    EXPECT_EQ(r.input_faces, m.triangles.size());
  }
  EXPECT_NE(read_text(dir.path() / "m_ascii.ply").find("format ascii 1.0"), std::string::npos);
  EXPECT_NE(read_text(dir.path() / "m_binary.ply").find("format binary_little_endian 1.0"),
            std::string::npos);
  EXPECT_EQ(dir.entries().size(), cases.size());  // no temporary files left
}

// The writers format a window of 16 chunks of 2^14 items at a time (io_write.cpp): a mesh of
// 600k vertices and 1.2M faces spans several windows, the last one short, with the chunk
// buffers reused. Every format reads back bit for bit, with UVs for the OBJ.
TEST(WriteMesh, RoundTripsAcrossSeveralFormattingWindows) {
  TempDir dir;
  const int side = 775;  // 775^2 = 600625 vertices, 2 * 774^2 = 1198152 faces
  TriangleMesh m;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i)
      m.positions.emplace_back(i + jitter(rng), j + jitter(rng), std::sin(0.01 * i * j));
  for (int j = 0; j + 1 < side; ++j)
    for (int i = 0; i + 1 < side; ++i) {
      const int a = j * side + i, b = a + 1, c = a + side, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  ASSERT_GT(m.positions.size(), std::size_t{16} << 14);
  std::vector<Vec2> uv(3 * m.triangles.size());
  for (std::size_t c = 0; c < uv.size(); ++c) {
    const Vec3& p = m.positions[static_cast<std::size_t>(m.triangles[c / 3][c % 3])];
    uv[c] = Vec2(p.x() / side, p.y() / side);
  }
  for (const auto& [file, binary] : std::vector<std::pair<std::string, bool>>{
           {"g.obj", true}, {"g.off", true}, {"g_ascii.ply", false}, {"g_binary.ply", true}}) {
    SCOPED_TRACE(file);
    WriteOptions options;
    options.binary = binary;
    if (file == "g.obj") options.corner_uvs = uv;
    write_mesh(dir.path() / file, m, options);
    expect_bit_exact(m, read_mesh(dir.path() / file).mesh);
    if (file == "g.obj") {
      const std::vector<Vec2> back = read_corner_uvs(dir.path() / file, m);
      ASSERT_EQ(back.size(), uv.size());
      for (std::size_t c = 0; c < uv.size(); ++c) ASSERT_EQ(back[c], uv[c]) << "corner " << c;
    }
  }
  EXPECT_EQ(dir.entries().size(), 4u);  // no temporary files left
}

TEST(WriteMesh, ReadWriteReadPreservesFixtures) {
  TempDir dir;
  for (const std::string fixture :
       {"cube_quads_crlf.obj", "pyramid_comments.off", "tetra_extras.ply", "tetra_ascii.stl"}) {
    SCOPED_TRACE(fixture);
    const ReadResult original = read_mesh(test::data_dir() / "io" / fixture);
    for (const std::string ext : {".obj", ".off", ".ply"}) {
      const fs::path out = dir.path() / ("copy" + ext);
      write_mesh(out, original.mesh);
      expect_bit_exact(original.mesh, read_mesh(out).mesh);
    }
  }
}

TEST(WriteMesh, ObjCornerUvsShareVtExceptAtSeams) {
  TempDir dir;
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  // Vertex 2 is on a seam: its two corners have different UVs; vertex 0's agree (-0.0 == 0.0).
  const std::vector<Vec2> uvs = {Vec2(0, 0),    Vec2(1, 0),     Vec2(1, 1),
                                 Vec2(-0.0, 0), Vec2(0.5, 0.5), Vec2(0, 1)};
  WriteOptions options;
  options.corner_uvs = uvs;
  write_mesh(dir.path() / "uv.obj", m, options);
  const std::string text = read_text(dir.path() / "uv.obj");
  std::size_t vt = 0;
  std::vector<std::string> faces;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("vt ", 0) == 0) ++vt;
    if (line.rfind("f ", 0) == 0) faces.push_back(line);
  }
  EXPECT_EQ(vt, 5u);
  EXPECT_EQ(faces, (std::vector<std::string>{"f 1/1 2/2 3/3", "f 1/1 3/4 4/5"}));
  expect_bit_exact(m, read_mesh(dir.path() / "uv.obj").mesh);
}

// The texture indices against a reference numbering (a map from (vertex, uv) to the index of
// its first corner), on a fan of 300 triangles around a hub, whose 300 corners take 7 uvs (one
// of them as both 0.0 and -0.0): the writer sorts the corners of such a vertex, and pairs those
// of the rim vertices; both must number in the order of first corners, across 5 format chunks
// of the faces' lines.
TEST(WriteMesh, ObjTextureIndicesAtAHighValenceVertexMatchAReferenceNumbering) {
  TempDir dir;
  TriangleMesh m;
  const int n = 300;
  m.positions.push_back(Vec3(0, 0, 0));
  for (int k = 0; k < n; ++k)
    m.positions.push_back(Vec3(std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n), 0));
  for (int k = 0; k < n; ++k) m.triangles.push_back({0, 1 + k, 1 + (k + 1) % n});
  // 20000 more faces, far away, so that the face lines span several chunks.
  for (int k = 0; k < 20000; ++k) {
    const int b = static_cast<int>(m.positions.size());
    m.positions.push_back(Vec3(10 + k, 0, 0));
    m.positions.push_back(Vec3(11 + k, 0, 0));
    m.positions.push_back(Vec3(10 + k, 1, 0));
    m.triangles.push_back({b, b + 1, b + 2});
  }
  std::vector<Vec2> uvs;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = m.triangles[f][static_cast<std::size_t>(c)];
      if (v == 0)
        uvs.push_back(f % 7 == 3   ? Vec2(-0.0, 0.0)
                      : f % 7 == 0 ? Vec2(0.0, 0.0)
                                   : Vec2(0.1 * static_cast<double>(f % 7), 0.5));
      else if (f < static_cast<std::size_t>(n))
        uvs.push_back(Vec2(
            v,
            c == 1 ? 0.0 : 0.25 * static_cast<double>(f % 2)));  // a seam at every other rim corner
      else
        uvs.push_back(Vec2(v, c));
    }
  WriteOptions options;
  options.corner_uvs = uvs;
  write_mesh(dir.path() / "fan.obj", m, options);
  std::map<std::tuple<int, std::uint64_t, std::uint64_t>, long long> index;
  std::vector<long long> expected(uvs.size());
  for (std::size_t c = 0; c < uvs.size(); ++c) {
    const auto key =
        std::tuple(m.triangles[c / 3][c % 3], std::bit_cast<std::uint64_t>(uvs[c].x() + 0.0),
                   std::bit_cast<std::uint64_t>(uvs[c].y() + 0.0));
    expected[c] = index.try_emplace(key, static_cast<long long>(index.size()) + 1).first->second;
  }
  const std::string text = read_text(dir.path() / "fan.obj");
  std::istringstream lines(text);
  std::size_t vt = 0, f = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("vt ", 0) == 0) ++vt;
    if (line.rfind("f ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    for (std::size_t k = 0; k < 3; ++k) {
      std::string corner;
      fields >> corner;
      const std::size_t slash = corner.find('/');
      ASSERT_EQ(std::stoi(corner.substr(0, slash)), m.triangles[f][k] + 1);
      ASSERT_EQ(std::stoll(corner.substr(slash + 1)), expected[3 * f + k]) << "face " << f;
    }
    ++f;
  }
  EXPECT_EQ(f, m.triangles.size());
  EXPECT_EQ(vt, index.size());
  EXPECT_EQ(read_corner_uvs(dir.path() / "fan.obj", m), uvs);
}

TEST(WriteMesh, RefusesInvalidMeshesAndLeavesNoFile) {
  TempDir dir;
  TriangleMesh nan_mesh = tetrahedron();
  nan_mesh.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  for (const std::string file : {"a.obj", "a.off", "a.ply"}) {
    EXPECT_THROW(write_mesh(dir.path() / file, nan_mesh), InvalidInput);
  }
  try {
    write_mesh(dir.path() / "b.ply", nan_mesh);
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 2"), std::string::npos) << e.what();
  }

  TriangleMesh bad_index = tetrahedron();
  bad_index.triangles[3][1] = 4;
  EXPECT_THROW(write_mesh(dir.path() / "c.obj", bad_index), InvalidInput);

  const TriangleMesh m = tetrahedron();
  const std::vector<Vec2> too_few(5, Vec2(0, 0));
  WriteOptions wrong_count;
  wrong_count.corner_uvs = too_few;
  EXPECT_THROW(write_mesh(dir.path() / "d.obj", m, wrong_count), InvalidInput);
  std::vector<Vec2> inf_uv(12, Vec2(0, 0));
  inf_uv[7].x() = std::numeric_limits<double>::infinity();
  WriteOptions inf_options;
  inf_options.corner_uvs = inf_uv;
  EXPECT_THROW(write_mesh(dir.path() / "e.obj", m, inf_options), InvalidInput);

  EXPECT_THROW(write_mesh(dir.path() / "f.stl", m), IOError);
  EXPECT_THROW(write_mesh(dir.path() / "f.xyz", m), IOError);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(WriteMesh, UnwritableTargetThrowsIOErrorAndLeavesNoTemporary) {
  TempDir dir;
  // The target is an existing non-empty directory: rename fails after the data is written.
  fs::create_directories(dir.path() / "taken.obj" / "inside");
  try {
    write_mesh(dir.path() / "taken.obj", tetrahedron());
    FAIL() << "no error";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("taken.obj"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"taken.obj"});
  EXPECT_THROW(write_mesh(dir.path() / "missing" / "x.obj", tetrahedron()), IOError);
}

TEST(WriteMesh, OverwritesAnExistingFile) {
  TempDir dir;
  const fs::path path = dir.path() / "m.off";
  std::ofstream(path) << "old contents";
  write_mesh(path, tetrahedron());
  EXPECT_EQ(read_mesh(path).mesh.triangles, tetrahedron().triangles);
}

// --- the shared real meshes ------------------------------------------------------------------

TEST(SharedMeshes, EveryIndexedFileReadsWithItsIndexedCounts) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  std::ifstream index(dir / "INDEX.tsv");
  std::string line;
  std::getline(index, line);
  std::vector<std::string> columns;
  {
    std::istringstream header(line);
    for (std::string c; std::getline(header, c, '\t');) columns.push_back(c);
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::size_t file_col = column("file"), v_col = column("V"), f_col = column("F");
  ASSERT_LT(std::max({file_col, v_col, f_col}), columns.size());

  int files = 0;
  while (std::getline(index, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string c; std::getline(row, c, '\t');) fields.push_back(c);
    ASSERT_GT(fields.size(), std::max({file_col, v_col, f_col})) << line;
    SCOPED_TRACE(fields[file_col]);
    ReadResult r;
    ASSERT_NO_THROW(r = read_mesh(dir / fields[file_col]));
    EXPECT_EQ(r.mesh.num_vertices(), std::stoi(fields[v_col]));
    EXPECT_EQ(r.input_faces, std::stoul(fields[f_col]));
    for (const Triangle& t : r.mesh.triangles) {
      for (const int v : t) ASSERT_TRUE(v >= 0 && v < r.mesh.num_vertices());
    }
    ++files;
  }
  EXPECT_EQ(files, 41);
}

TEST(SharedMeshes, NotesDescribeWhatTheReaderDid) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const ReadResult amo = read_mesh(dir / "amo.off");
  EXPECT_TRUE(has_note(amo, "little-endian"));
  const ReadResult halftunnel = read_mesh(dir / "halftunnel.off");
  EXPECT_EQ(halftunnel.polygons_triangulated, 784u);
  EXPECT_TRUE(has_note(halftunnel, "fan-triangulated 784 polygons (4-gons: 784)"));
  EXPECT_EQ(halftunnel.mesh.num_faces(), 2 * 784);
  const ReadResult ico = read_mesh(dir / "icosahedron_binary.stl");
  EXPECT_TRUE(has_note(ico, "welded 60 corners into 12 vertices"));
}

TEST(SharedMeshes, BinaryPlyRoundTripIsBitExact) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  TempDir tmp;
  const ReadResult horse = read_mesh(dir / "horse.ply");
  write_mesh(tmp.path() / "horse.ply", horse.mesh);
  write_mesh(tmp.path() / "horse.obj", horse.mesh);
  expect_bit_exact(horse.mesh, read_mesh(tmp.path() / "horse.ply").mesh);
  expect_bit_exact(horse.mesh, read_mesh(tmp.path() / "horse.obj").mesh);
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

// Per-corner texture coordinates written with WriteOptions::corner_uvs read back exactly, and a
// file of another mesh (or without `vt`) is refused naming the face.
TEST(CornerUvs, RoundTripAndRefusals) {
  const TriangleMesh m = test::grid(4, 3);
  std::vector<Vec2> uv;
  for (std::size_t c = 0; c < 3 * m.triangles.size(); ++c) uv.emplace_back(0.1 * static_cast<double>(c), -1.0 / (1.0 + static_cast<double>(c)));
  const auto dir = std::filesystem::temp_directory_path();
  const auto path = dir / ("ricci_corner_uv_" + std::to_string(::getpid()) + ".obj");
  WriteOptions w;
  w.corner_uvs = uv;
  write_mesh(path, m, w);
  EXPECT_EQ(read_corner_uvs(path, m), uv);
  const TriangleMesh other = test::grid(3, 4);
  try {
    read_corner_uvs(path, other);
    ADD_FAILURE() << "no throw";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("face "), std::string::npos) << e.what();
  }
  write_mesh(path, m);  // no vt
  EXPECT_THROW(read_corner_uvs(path, m), FormatError);
  std::filesystem::remove(path);
  EXPECT_THROW(read_corner_uvs(path, m), IOError);
}

}  // namespace
}  // namespace ricci
