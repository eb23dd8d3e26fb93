# libFuzzer targets for the mesh readers (RICCI_BUILD_FUZZ=ON, CXX=clang++). The readers and what
# they need (with the validation and the halfedge construction, whose verdicts each read mesh
# must agree on) are compiled again here with the sanitizers, instead of linking the normal
# `ricci` target, so the fuzz build instruments exactly the code under test and nothing else.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RICCI_BUILD_FUZZ needs clang (configure with CXX=clang++)")
endif()

set(RICCI_FUZZ_SANITIZERS address,undefined)

add_library(ricci_io_fuzz STATIC
  ${PROJECT_SOURCE_DIR}/src/error.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/io_common.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/io_obj.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/io_off.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/io_ply.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/io_stl.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/edge_table.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/surface_mesh.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/validate.cpp
)
target_include_directories(ricci_io_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(ricci_io_fuzz PUBLIC Eigen3::Eigen TBB::tbb PRIVATE fmt::fmt ricci_warnings)
# Undefined behaviour aborts (no recovery), so the fuzzer reports it as a crash.
target_compile_options(ricci_io_fuzz PUBLIC
  -fsanitize=fuzzer-no-link,${RICCI_FUZZ_SANITIZERS} -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g)

foreach(format obj off ply stl)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE ricci_io_fuzz fmt::fmt ricci_warnings)
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,${RICCI_FUZZ_SANITIZERS})
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,${RICCI_FUZZ_SANITIZERS})
endforeach()

# The flows and maps behind `ricci map`: the whole library and the job layer compiled again with
# the sanitizers (same sources as the `ricci` and `ricci_app` targets).
get_target_property(RICCI_FUZZ_LIB_SOURCES ricci SOURCES)
list(TRANSFORM RICCI_FUZZ_LIB_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/src/)
add_library(ricci_all_fuzz STATIC ${RICCI_FUZZ_LIB_SOURCES} ${PROJECT_SOURCE_DIR}/app/map_job.cpp)
target_include_directories(ricci_all_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/app)
# quadmath.h lives in GCC's own include folder, which clang does not search and whose other
# headers (intrinsics) clashes with clang's: that one header is copied into a folder of its own.
execute_process(COMMAND gcc -print-file-name=include OUTPUT_VARIABLE RICCI_GCC_INCLUDE
                OUTPUT_STRIP_TRAILING_WHITESPACE)
find_file(RICCI_QUADMATH_H quadmath.h PATHS ${RICCI_GCC_INCLUDE} NO_DEFAULT_PATH REQUIRED)
file(COPY ${RICCI_QUADMATH_H} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/quadmath-only)
target_include_directories(ricci_all_fuzz SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/quadmath-only)
target_link_libraries(ricci_all_fuzz PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
                      quadmath TBB::tbb ${RICCI_MPFR} ${RICCI_GMP} PRIVATE ricci_warnings)
if(RICCI_WITH_CHOLMOD)
  target_link_libraries(ricci_all_fuzz PUBLIC CHOLMOD::CHOLMOD)
  target_compile_definitions(ricci_all_fuzz PRIVATE RICCI_WITH_CHOLMOD=1)
endif()
target_compile_options(ricci_all_fuzz PUBLIC
  -fsanitize=fuzzer-no-link,${RICCI_FUZZ_SANITIZERS} -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g)
foreach(target flow map order)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ricci_all_fuzz ricci_warnings)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${RICCI_FUZZ_SANITIZERS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${RICCI_FUZZ_SANITIZERS})
endforeach()
