# dpbuild: model to store; dpinfo: inspect and check a store; dpbench: the
# codec table, and with the client the paper's tables (--paper, headless).
add_executable(dpbuild dpbuild.cpp dpbuild_points.cpp progress_bar.cpp)
target_link_libraries(dpbuild PRIVATE dp_mesh dp_builder dp_simplify CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(dpinfo dpinfo.cpp)
target_link_libraries(dpinfo PRIVATE dp_codec dp_simplify CLI11::CLI11 nlohmann_json::nlohmann_json)
dp_install(dpbuild dpinfo)

if(DP_BUILD_CLIENT)
  add_executable(dpbench dpbench.cpp dpbench_paper.cpp)
  target_link_libraries(dpbench PRIVATE dp_builder dp_simplify dp_render CLI11::CLI11 nlohmann_json::nlohmann_json)
  dp_install(dpbench)
endif()
