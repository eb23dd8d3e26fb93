find_package(GTest REQUIRED)
include(GoogleTest)

# Real meshes: tests/data (small, permissively licensed, shipped) and ../shared/meshes (read in
# place; tests that need them skip with a message when the folder is absent).
set(RICCI_SHARED_MESHES_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH
    "Folder of the shared real meshes (INDEX.tsv)")

function(ricci_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ricci GTest::gtest_main fmt::fmt ricci_warnings)
  target_compile_definitions(${name} PRIVATE
    RICCI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    RICCI_SHARED_MESHES_DIR="${RICCI_SHARED_MESHES_DIR}"
    RICCI_CLI_PATH="$<TARGET_FILE:ricci_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

ricci_add_test(test_surface_mesh)
ricci_add_test(test_io)
ricci_add_test(test_malformed)
ricci_add_test(test_validate)
ricci_add_test(test_shared_meshes)
ricci_add_test(test_cli)
# GCC 12 reports a bogus -Wrestrict inside std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_cli PRIVATE -Wno-restrict)
endif()
ricci_add_test(test_linalg)
ricci_add_test(test_nested_dissection)
target_compile_definitions(test_linalg PRIVATE RICCI_EXPECT_CHOLMOD=$<BOOL:${RICCI_WITH_CHOLMOD}>)
target_include_directories(test_linalg PRIVATE ${PROJECT_SOURCE_DIR}/app)  # blas_threads.hpp
target_link_libraries(test_linalg PRIVATE ${CMAKE_DL_LIBS})
ricci_add_test(test_geometry)
ricci_add_test(test_flow_hessian)
ricci_add_test(test_inexact_newton)
ricci_add_test(test_flow)
ricci_add_test(test_flow_shared)
ricci_add_test(test_ricci_energy)
ricci_add_test(test_maps)
ricci_add_test(test_free_boundary_map)
ricci_add_test(test_maps_shared)
ricci_add_test(test_sphere_map)
ricci_add_test(test_untangle)
ricci_add_test(test_homology)
ricci_add_test(test_flip_tracking)
ricci_add_test(test_dirichlet_domain)
ricci_add_test(test_quad)
target_link_libraries(test_quad PRIVATE quadmath)
ricci_add_test(test_fundamental_domain)
ricci_add_test(test_render)
ricci_add_test(test_view)
ricci_add_test(test_surface_word)
ricci_add_test(test_canonical_system)
ricci_add_test(test_torus_map)
ricci_add_test(test_hyperbolic_map)
ricci_add_test(test_cone_map)
ricci_add_test(test_stress)
target_link_libraries(test_stress PRIVATE ricci_app)
