// Where the tests find their meshes and the CLI binary.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace ricci::test {

inline std::filesystem::path data_dir() {
  return RICCI_TEST_DATA_DIR;
}
inline std::filesystem::path cli_path() {
  return RICCI_CLI_PATH;
}

// ../shared/meshes, or $RICCI_SHARED_MESHES when set. Empty when absent.
inline std::filesystem::path shared_meshes_dir() {
  std::filesystem::path dir = RICCI_SHARED_MESHES_DIR;
  if (const char* env = std::getenv("RICCI_SHARED_MESHES")) dir = env;
  return std::filesystem::exists(dir / "INDEX.tsv") ? dir : std::filesystem::path{};
}

}  // namespace ricci::test

// Skips the current test, visibly, when ../shared/meshes is not there.
#define RICCI_REQUIRE_SHARED_MESHES(dir_var)                                \
  const std::filesystem::path dir_var = ::ricci::test::shared_meshes_dir(); \
  if (dir_var.empty()) GTEST_SKIP() << "../shared/meshes not found: skipping real-mesh test"
