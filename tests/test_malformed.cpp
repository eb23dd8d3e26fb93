// The readers against a corpus of broken files (tests/data/malformed): each must be refused with
// an IOError (no other exception, no crash) whose message names the file, the place (line or
// byte) and the defect. The table below holds the expected message after the file name, so a
// reader that fails for the wrong reason, or at the wrong place, fails the test.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <set>
#include <string>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::string>& expected_messages() {
  static const std::map<std::string, std::string> table = {
      {"bom_only.obj", ": no faces"},
      {"bom_only.off", ":1: empty file, expected the OFF header"},
      {"bom_only.ply", ":1: not a PLY file: the first line is not 'ply'"},
      {"bom_only.stl", ": neither binary STL (only 3 bytes, less than the 84-byte header) nor "},
      {"empty.obj", ": no faces"},
      {"empty.off", ":1: empty file, expected the OFF header"},
      {"empty.ply", ":1: not a PLY file: the first line is not 'ply'"},
      {"empty.stl", ": neither binary STL (only 0 bytes, less than the 84-byte header) nor "},
      {"obj_absurd_index.obj", ":4: face has index '99999999999999999999' which is out of range"},
      {"obj_coordinate_overflow.obj",
       ":2: vertex 2 has coordinate '1e999' out of the range of a double"},
      {"obj_face_index_garbage_suffix.obj",
       ":4: face vertex '2x' is not an index (v, v/vt, v//vn or v/vt/vn)"},
      {"obj_face_two_vertices.obj", ":4: face has 2 vertices, needs at least 3"},
      {"obj_garbage.obj", ": no faces (and 3 lines with unknown keywords, first: "},
      {"obj_index_out_of_range.obj", ":4: face has index 4 but the file has 3 vertices"},
      {"obj_index_zero.obj", ":4: face has index 0 (OBJ indices start at 1)"},
      {"obj_inf_coordinate.obj", ":3: vertex 3 has a non-finite coordinate (0, -inf, 0)"},
      {"obj_nan_coordinate.obj", ":2: vertex 2 has a non-finite coordinate (nan, 0, 0)"},
      {"obj_negative_index_out_of_range.obj",
       ":4: face has relative index -4 but only 3 vertices precede it"},
      {"obj_non_numeric_coordinate.obj",
       ":2: vertex 2 has a coordinate that is not a number: 'abc'"},
      {"obj_non_numeric_index.obj",
       ":4: face vertex 'two' is not an index (v, v/vt, v//vn or v/vt/vn)"},
      {"obj_truncated.obj", ":5: vertex 4 has 2 coordinates, needs 3"},
      {"obj_vertex_two_coordinates.obj", ":2: vertex 2 has 2 coordinates, needs 3"},
      {"obj_zero_faces.obj", ": no faces"},
      {"off_4d_unsupported.off",
       ":1: '4OFF' (4-dimensional or n-dimensional OFF) is not supported, only"},
      {"off_absurd_vertex_count.off",
       ":5: file ends where the coordinate y of vertex 2 of 1000000000000 was "},
      {"off_binary_absurd_counts.off", ": byte 83: file ends inside vertex 5 of 2147483647"},
      {"off_binary_coff_unsupported.off",
       ":1: binary 'COFF' is not supported, only binary OFF without extra vert"},
      {"off_binary_index_out_of_range.off",
       ": byte 83: face 0 has index 7 but the file has 4 vertices"},
      {"off_binary_nan_coordinate.off",
       ": byte 47: vertex 2 has a non-finite coordinate (nan, 1, 0)"},
      {"off_binary_truncated.off", ": byte 115: file ends inside face 2 of 4"},
      {"off_face_two_vertices.off", ":7: face 0 has 2 vertices, needs at least 3"},
      {"off_garbage.off",
       ":1: expected the OFF header keyword, found 'n\\xcf0\\x91\\xf2S\\xb4\\x15v\\x"},
      {"off_index_out_of_range.off", ":7: face 0 has index 4 but the file has 4 vertices"},
      {"off_inf_coordinate.off", ":6: vertex 3 has a non-finite coordinate (0, 0, inf)"},
      {"off_missing_header.off", ":1: expected the OFF header keyword, found '4'"},
      {"off_nan_coordinate.off", ":4: vertex 1 has a non-finite coordinate (1, nan, 0)"},
      {"off_negative_count.off", ":2: negative count (-4 vertices, 4 faces)"},
      {"off_negative_index.off", ":7: face 0 has index -1 but the file has 4 vertices"},
      {"off_non_numeric.off", ":4: coordinate z of vertex 1 of 4 is not a number: 'zero'"},
      {"off_truncated.off", ":9: file ends where the index 2 of face 2 of 4 was expected"},
      {"off_zero_faces.off", ": no faces"},
      {"ply_absurd_vertex_count.ply",
       ":3: vertex count 99999999999 is more than the 2147483647 this reader s"},
      {"ply_binary_absurd_face_count.ply", ": byte 278: file ends inside face 4 of 4000000000"},
      {"ply_binary_index_out_of_range.ply",
       ": byte 223: face 0 has index 1000 but the file has 4 vertices"},
      {"ply_binary_inf_coordinate.ply",
       ": byte 193: vertex 2 has a non-finite coordinate (0, inf, 0)"},
      {"ply_binary_negative_list_length.ply",
       ": byte 215: face 0 has negative list length -3 for 'vertex_indices'"},
      {"ply_binary_truncated_mid_record.ply", ": byte 257: file ends inside face 3 of 4"},
      {"ply_data_before_header.ply", ":1: not a PLY file: the first line is not 'ply'"},
      {"ply_face_two_vertices.ply", ":14: face 0 has 2 vertices, needs at least 3"},
      {"ply_face_without_vertex_indices.ply",
       ":7: face element has no vertex_indices list property"},
      {"ply_garbage.ply", ":1: not a PLY file: the first line is not 'ply'"},
      {"ply_index_out_of_range.ply", ":14: face 0 has index 4 but the file has 4 vertices"},
      {"ply_list_count_float.ply", ":8: list count type 'float' is not an integer type"},
      {"ply_missing_end_header.ply", ":9: file ends inside the header (no end_header line)"},
      {"ply_nan_coordinate.ply", ":12: vertex 2 has a non-finite coordinate (0, nan, 0)"},
      {"ply_negative_index.ply", ":14: face 0 has index -1 but the file has 4 vertices"},
      {"ply_non_numeric.ply", ":12: property 'x' of vertex 2 of 4 is not a number: 'zero'"},
      {"ply_property_before_element.ply", ":3: property before any element"},
      {"ply_tristrips_negative_index.ply", ":14: strip 0 has index -2 but the file has 4 vertices"},
      {"ply_truncated_ascii.ply",
       ":15: file ends where the property 'vertex_indices' of face 1 of 2 was "},
      {"ply_unknown_format.ply",
       ":2: unknown format 'binary_middle_endian' (expected ascii, binary_litt"},
      {"ply_unknown_property_type.ply", ":5: unknown property type 'float128'"},
      {"ply_vertex_without_z.ply", ":3: vertex element has no property 'z'"},
      {"ply_zero_faces.ply", ": no faces"},
      {"stl_absurd_count.stl",
       ": neither binary STL (the header says 4000000000 triangles, which need"},
      {"stl_absurd_count_solid_header.stl",
       ": neither binary STL (the header says 4000000000 triangles, which need"},
      {"stl_ascii_inf_coordinate.stl",
       ":12: corner 1 of facet 1 has a non-finite coordinate (inf, 0, 0)"},
      {"stl_ascii_missing_endloop.stl", ":15: facet 1: expected 'endloop', found 'endfacet'"},
      {"stl_ascii_missing_endsolid.stl", ":9: file ends without 'endsolid'"},
      {"stl_ascii_non_numeric.stl",
       ":5: coordinate x of corner 1 of facet 0 is not a number: 'one'"},
      {"stl_ascii_two_vertices.stl", ":6: facet 0: expected 'vertex', found 'endloop'"},
      {"stl_ascii_zero_facets.stl", ": no faces"},
      {"stl_garbage.stl", ": neither binary STL (the header says 2149563997 triangles, which need"},
      {"stl_nan_coordinate_binary.stl",
       ": byte 120: corner 1 of facet 0 has a non-finite coordinate (nan, 0, 0"},
      {"stl_truncated_ascii.stl", ":13: file ends inside facet 1, expected 'vertex'"},
      {"stl_truncated_binary.stl",
       ": neither binary STL (the header says 4 triangles, which need 284 byte"},
      {"stl_zero_faces_binary.stl", ": no faces"},
  };
  return table;
}

fs::path corpus_dir() {
  return test::data_dir() / "malformed";
}

TEST(Malformed, CorpusAndTableAgree) {
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(corpus_dir())) {
    files.insert(entry.path().filename().string());
  }
  EXPECT_GE(files.size(), 35u);
  for (const std::string& file : files) EXPECT_TRUE(expected_messages().contains(file)) << file;
  for (const auto& [file, message] : expected_messages()) EXPECT_TRUE(files.contains(file)) << file;
}

TEST(Malformed, EveryFileIsRefusedWithItsIOError) {
  for (const auto& [file, expected] : expected_messages()) {
    SCOPED_TRACE(file);
    const fs::path path = corpus_dir() / file;
    ASSERT_TRUE(fs::exists(path));
    try {
      read_mesh(path);
      ADD_FAILURE() << "read without error";
    } catch (const IOError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string() + expected), std::string::npos)
          << "message: " << what << "\nexpected to contain: " << path.string() + expected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an IOError: " << e.what();
    }
  }
}

// The corpus covers, for each format, the defects every reader must catch.
TEST(Malformed, CorpusCoversTheRequiredDefects) {
  const auto covered = [](const std::string& ext, std::initializer_list<const char*> words) {
    for (const auto& [file, message] : expected_messages()) {
      if (!file.ends_with("." + ext)) continue;
      bool all = true;
      for (const char* w : words) all = all && file.find(w) != std::string::npos;
      if (all) return true;
    }
    return false;
  };
  for (const std::string ext : {"obj", "off", "ply", "stl"}) {
    SCOPED_TRACE(ext);
    for (const char* defect : {"truncated", "garbage", "absurd", "nan", "inf", "zero_faces",
                               "non_numeric", "empty", "bom_only"}) {
      EXPECT_TRUE(covered(ext, {defect}) ||
                  (std::string(defect) == "zero_faces" && covered(ext, {"zero_facets"})))
          << defect;
    }
    if (ext != "stl") {  // STL has no indices
      EXPECT_TRUE(covered(ext, {"index_out_of_range"}));
      EXPECT_TRUE(covered(ext, {"negative_index"}));
      EXPECT_TRUE(covered(ext, {"two_vertices"}));
    }
  }
}

// A header claiming billions of elements must be refused from the bytes that are there, without
// allocating for the claim or looping over it.
TEST(Malformed, HugeCountsInMemoryAreRefusedQuickly) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
       "property float x\nproperty float y\nproperty float z\nelement face 1\n"
       "property list uchar int vertex_indices\nend_header\n0123456789ab"},
      {"ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
       "property float y\nproperty float z\nelement face 4000000000\n"
       "property list uchar int vertex_indices\nend_header\n" +
           std::string(36, '\0') + std::string(13, '\0')},
      {"ply",
       "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\n"
       "property float y\nproperty float z\nelement nothing 999999999999999\n"
       "element face 4000000000\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n"},
      {"off", "OFF\n2000000000 2000000000 0\n0 0 0\n"},
      {"off", std::string("OFF BINARY\n\x7f\xff\xff\xff\x7f\xff\xff\xff\0\0\0\0", 23)},
      {"stl", std::string(80, 's') + std::string("\xff\xff\xff\xff", 4) + std::string(50, '\0')},
      {"obj", "v 0 0 0\nf 1 2 2147483648000\n"},
  };
  for (const auto& [format, data] : cases) {
    SCOPED_TRACE(data.substr(0, 60));
    const auto start = std::chrono::steady_clock::now();
    const MeshFormat f = format == "ply"   ? MeshFormat::ply
                         : format == "off" ? MeshFormat::off
                         : format == "stl" ? MeshFormat::stl
                                           : MeshFormat::obj;
    EXPECT_THROW(read_mesh_data({data.data(), data.size()}, f, "huge"), IOError);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 0.5);
  }
}

TEST(Malformed, DirectoryAndMissingFileAreIOErrors) {
  EXPECT_THROW(read_mesh(corpus_dir() / "does_not_exist.ply"), IOError);
  const fs::path dir = fs::temp_directory_path() / "ricci_malformed_dir.obj";
  fs::create_directories(dir);
  EXPECT_THROW(read_mesh(dir), IOError);
  fs::remove(dir);
}

}  // namespace
}  // namespace ricci
