set(RICCI_BENCH_SHARED_MESHES_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH
    "Folder of the shared real meshes read by bench_io and bench_map (RICCI_SHARED_MESHES overrides at run time)")

add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE ricci fmt::fmt ricci_warnings)
target_compile_definitions(bench_io PRIVATE
  RICCI_SHARED_MESHES_DIR="${RICCI_BENCH_SHARED_MESHES_DIR}")

add_executable(bench_flow bench_flow.cpp)
target_link_libraries(bench_flow PRIVATE ricci fmt::fmt nlohmann_json::nlohmann_json ricci_warnings
                      ${CMAKE_DL_LIBS})
target_include_directories(bench_flow PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_compile_definitions(bench_flow PRIVATE RICCI_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  RICCI_SHARED_MESHES_DIR="${RICCI_BENCH_SHARED_MESHES_DIR}" RICCI_CLI_PATH="$<TARGET_FILE:ricci_cli>")
add_dependencies(bench_flow ricci_cli)

# CGAL's parameterizations (GPL-3.0+) as a baseline: only cgal_param includes CGAL, and only
# bench_map runs it, as a separate program. Nothing else links CGAL. Without CGAL, bench_map says
# so and measures ricci alone.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(cgal_param cgal_param.cpp)
  # CGAL's headers come from an imported target, so they are system includes and our warning
  # flags (and -Werror) apply to cgal_param.cpp alone.
  target_link_libraries(cgal_param PRIVATE CGAL::CGAL Eigen3::Eigen ricci_warnings)
  target_compile_definitions(cgal_param PRIVATE CGAL_EIGEN3_ENABLED)
endif()

add_executable(bench_map bench_map.cpp)
target_link_libraries(bench_map PRIVATE ricci fmt::fmt nlohmann_json::nlohmann_json ricci_warnings)
target_include_directories(bench_map PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_compile_definitions(bench_map PRIVATE
  RICCI_SHARED_MESHES_DIR="${RICCI_BENCH_SHARED_MESHES_DIR}"
  RICCI_CLI_PATH="$<TARGET_FILE:ricci_cli>")
add_dependencies(bench_map ricci_cli)
if(TARGET cgal_param)
  target_compile_definitions(bench_map PRIVATE RICCI_CGAL_PARAM_PATH="$<TARGET_FILE:cgal_param>")
  add_dependencies(bench_map cgal_param)
endif()

add_executable(bench_closed bench_closed.cpp)
target_link_libraries(bench_closed PRIVATE ricci nlohmann_json::nlohmann_json ricci_warnings)
target_compile_definitions(bench_closed PRIVATE
  RICCI_SHARED_MESHES_DIR="${RICCI_BENCH_SHARED_MESHES_DIR}"
  RICCI_CLI_PATH="$<TARGET_FILE:ricci_cli>")
