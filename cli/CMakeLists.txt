add_executable(ricci_cli main.cpp info.cpp repair.cpp flow.cpp map.cpp batch.cpp view.cpp output.cpp)
set_target_properties(ricci_cli PROPERTIES OUTPUT_NAME ricci)
target_link_libraries(ricci_cli PRIVATE ricci ricci_app CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                      ricci_warnings)

# three.js for `ricci view`, from npm (scripts/install-deps.sh puts it in .deps/).
set(RICCI_THREE_JS "${PROJECT_SOURCE_DIR}/.deps/node_modules/three/build/three.min.js" CACHE FILEPATH
    "three.min.js bundled into ricci view pages")
if(EXISTS "${RICCI_THREE_JS}")
  set(three_cpp "${CMAKE_CURRENT_BINARY_DIR}/three_js.cpp")
  add_custom_command(OUTPUT "${three_cpp}"
    COMMAND ${CMAKE_COMMAND} -DTHREE_JS=${RICCI_THREE_JS} -DOUT=${three_cpp}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_three.cmake
    DEPENDS "${RICCI_THREE_JS}" ${CMAKE_CURRENT_SOURCE_DIR}/embed_three.cmake VERBATIM)
  target_sources(ricci_cli PRIVATE "${three_cpp}")
  target_compile_definitions(ricci_cli PRIVATE RICCI_HAVE_THREE_JS=1)
else()
  message(STATUS "three.js not found at ${RICCI_THREE_JS}: ricci view will refuse to run "
                 "(scripts/install-deps.sh installs it)")
endif()
