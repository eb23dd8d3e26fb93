add_executable(ricci_cli main.cpp info.cpp repair.cpp flow.cpp map.cpp batch.cpp output.cpp)
set_target_properties(ricci_cli PROPERTIES OUTPUT_NAME ricci)
target_link_libraries(ricci_cli PRIVATE ricci ricci_app CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                      ricci_warnings)
