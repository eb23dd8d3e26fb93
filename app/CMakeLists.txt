# The front ends' shared job layer: map dispatch and the report contract (links the library).
add_library(ricci_app STATIC map_job.cpp)
target_include_directories(ricci_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ricci_app PUBLIC ricci nlohmann_json::nlohmann_json PRIVATE fmt::fmt ricci_warnings)
set_target_properties(ricci_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
