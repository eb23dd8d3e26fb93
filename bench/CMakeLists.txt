set(RICCI_BENCH_SHARED_MESHES_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH
    "Folder of the shared real meshes read by bench_io (RICCI_SHARED_MESHES overrides at run time)")

add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE ricci fmt::fmt ricci_warnings)
target_compile_definitions(bench_io PRIVATE
  RICCI_SHARED_MESHES_DIR="${RICCI_BENCH_SHARED_MESHES_DIR}")

add_executable(bench_flow bench_flow.cpp)
target_link_libraries(bench_flow PRIVATE ricci fmt::fmt ricci_warnings)
target_compile_definitions(bench_flow PRIVATE RICCI_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
