# The front ends' shared job layer: map dispatch and the report contract (links the library).
add_library(ricci_app STATIC map_job.cpp)
target_include_directories(ricci_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# ${CMAKE_DL_LIBS}: dlsym in blas_threads.hpp (in libc from glibc 2.34, libdl before).
target_link_libraries(ricci_app PUBLIC ricci nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
                      PRIVATE fmt::fmt ricci_warnings)
set_target_properties(ricci_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
