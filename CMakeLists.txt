cmake_minimum_required(VERSION 3.20)
project(ricci VERSION 0.1.0 LANGUAGES CXX)

option(RICCI_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RICCI_BUILD_BENCH "Build the benchmarks" ON)
option(RICCI_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(RICCI_WITH_CHOLMOD "Use CHOLMOD for sparse Cholesky (else Eigen's SimplicialLDLT)" ON)
option(RICCI_WERROR "Treat warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings for our own targets only (not for the Debian headers we include).
add_library(ricci_warnings INTERFACE)
target_compile_options(ricci_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(RICCI_WERROR)
  target_compile_options(ricci_warnings INTERFACE -Werror)
endif()

add_subdirectory(src)
add_subdirectory(cli)

if(RICCI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RICCI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RICCI_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
