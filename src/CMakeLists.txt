add_library(ricci STATIC
  error.cpp
  mesh/edge_table.cpp
  mesh/surface_mesh.cpp
  mesh/io_common.cpp
  mesh/io_obj.cpp
  mesh/io_off.cpp
  mesh/io_ply.cpp
  mesh/io_stl.cpp
  mesh/io_write.cpp
  mesh/topology_summary.cpp
  mesh/validate.cpp
  mesh/repair.cpp
  mesh/subdivide.cpp
  linalg/sparse_cholesky.cpp
  linalg/nested_dissection.cpp
  linalg/supernodal_solve.cpp
  geometry/triangle.cpp
  geometry/edge_lengths.cpp
  geometry/hyperbolic_subdivision.cpp
  flow/conformal_structure.cpp
  flow/metric_state.cpp
  flow/targets.cpp
  flow/delaunay_flips.cpp
  flow/hessian_assembly.cpp
  flow/ricci_flow.cpp
  flow/polish_metric.cpp
  flow/ricci_energy.cpp
  layout/flat_layout.cpp
  layout/sphere_layout.cpp
  layout/untangle.cpp
  layout/hyperbolic_layout.cpp
  layout/fundamental_polygon.cpp
  layout/dirichlet_domain.cpp
  layout/harmonic_untangle.cpp
  render/domain_svg.cpp
  render/checkerboard.cpp
  topology/shortest_paths.cpp
  topology/homology.cpp
  topology/flip_tracking.cpp
  topology/surface_word.cpp
  topology/fundamental_domain.cpp
  topology/canonical_system.cpp
  quality/distortion.cpp
  maps/map_common.cpp
  maps/disk_map.cpp
  maps/free_boundary_map.cpp
  maps/annulus_map.cpp
  maps/circle_domain_map.cpp
  maps/sphere_map.cpp
  maps/torus_map.cpp
  maps/hyperbolic_map.cpp
  maps/binary128_generators.cpp
  maps/multiprecision_generators.cpp
  maps/cone_map.cpp
)
target_include_directories(ricci PUBLIC ${PROJECT_SOURCE_DIR}/include)
# binary128 (layout/quad.hpp): libquadmath ships with GCC. 384 bits (layout/mpfr.hpp): GNU MPFR
# (libmpfr-dev, LGPL-3, linked dynamically).
find_library(RICCI_MPFR mpfr REQUIRED)
find_library(RICCI_GMP gmp REQUIRED)
target_link_libraries(ricci PUBLIC Eigen3::Eigen PRIVATE fmt::fmt ricci_warnings quadmath TBB::tbb
                      ${RICCI_MPFR} ${RICCI_GMP})
set_target_properties(ricci PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(RICCI_WITH_CHOLMOD)
  target_link_libraries(ricci PRIVATE CHOLMOD::CHOLMOD)
  target_compile_definitions(ricci PRIVATE RICCI_WITH_CHOLMOD=1)
endif()
