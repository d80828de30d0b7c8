foreach(tool dpbuild dpinfo dpbench)
  add_executable(${tool} ${tool}.cpp)
  target_link_libraries(${tool} PRIVATE dp_common CLI11::CLI11 nlohmann_json::nlohmann_json)
endforeach()

# --paper renders headless: the paper's tables (dpbench_paper.cpp).
target_sources(dpbench PRIVATE dpbench_paper.cpp)
target_link_libraries(dpbench PRIVATE dp_render)
