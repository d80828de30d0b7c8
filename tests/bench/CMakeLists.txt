add_executable(dp_bench_sampling bench_sampling.cpp)
target_link_libraries(dp_bench_sampling PRIVATE dp_surface benchmark::benchmark)
add_executable(dp_bench_codecs bench_codecs.cpp)
target_link_libraries(dp_bench_codecs PRIVATE dp_builder benchmark::benchmark)

# dpbench --paper --quick, checked for complete and finite results (label bench, not unit:
# it renders for about a minute).
add_test(NAME bench.quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_results.sh ${CMAKE_BINARY_DIR})
set_tests_properties(bench.quick PROPERTIES LABELS bench TIMEOUT 300)
