add_executable(dp_bench_sampling bench_sampling.cpp)
target_link_libraries(dp_bench_sampling PRIVATE dp_surface benchmark::benchmark)
add_executable(dp_bench_simplify bench_simplify.cpp)
target_link_libraries(dp_bench_simplify PRIVATE dp_simplify benchmark::benchmark)
add_executable(dp_bench_codecs bench_codecs.cpp)
target_link_libraries(dp_bench_codecs PRIVATE dp_builder benchmark::benchmark)

# dpbench --paper --quick, checked for complete and finite results (label bench, not unit:
# it renders for about a minute).
add_test(NAME bench.quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_results.sh ${CMAKE_BINARY_DIR})
set_tests_properties(bench.quick PROPERTIES LABELS bench TIMEOUT 300)
# Curvature estimation throughput (meshes and clouds, 2 threads): run by hand, build/bin/dp_bench_curvature.
add_executable(dp_bench_curvature bench_curvature.cpp)
target_link_libraries(dp_bench_curvature PRIVATE dp_mesh benchmark::benchmark)
# dpbuild on real scans from libcgal-demo (fetched into the build folder; skipped offline).
add_test(NAME mesh.real_data COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/real_data.sh ${CMAKE_BINARY_DIR})
set_tests_properties(mesh.real_data PROPERTIES LABELS mesh TIMEOUT 600 SKIP_RETURN_CODE 77)
# bench/multires.py --smoke: two tiny hierarchies, two views, streamed through the emulated link
# (or dpserve --rate without a network namespace), checked for complete results and the
# streaming invariants; no speed is asserted.
add_test(NAME bench.multires_smoke
         COMMAND bash -c "rm -rf \"$1\" \"$1.cache\" && python3 \"$0/bench/multires.py\" --smoke --bin \"$2\" --out \"$1\" --cache \"$1.cache\" && python3 \"$0/tests/bench/check_multires.py\" \"$1\" 2 2"
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/multires-smoke ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(bench.multires_smoke PROPERTIES LABELS bench TIMEOUT 600)
