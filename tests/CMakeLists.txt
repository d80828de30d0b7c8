include(GoogleTest)

# All unit tests in one binary: one link step, one discovery pass.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(dp_unit_tests ${unit_sources})
target_link_libraries(dp_unit_tests PRIVATE dp_mesh dp_builder dp_simplify dp_client dp_net dp_protocol dp_server dp_http GTest::gtest_main)
target_compile_definitions(dp_unit_tests PRIVATE DP_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data/models"
                                                 DP_TEST_FUZZ_CHUNK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_chunk_decoder")
gtest_discover_tests(dp_unit_tests TEST_FILTER "-SimplifyTeapot.*:CurvatureCloud.*" PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The full-size teapot simplification: too slow for the sanitizer pass, so not labelled unit.
add_test(NAME simplify.teapot COMMAND dp_unit_tests --gtest_filter=SimplifyTeapot.*)
set_tests_properties(simplify.teapot PROPERTIES LABELS simplify ENVIRONMENT DP_SLOW_TESTS=1 TIMEOUT 600)
# The estimator on 100k-point torus clouds against ground truth: seconds each, so not labelled unit.
add_test(NAME mesh.curvature_clouds COMMAND dp_unit_tests --gtest_filter=CurvatureCloud.*)
set_tests_properties(mesh.curvature_clouds PROPERTIES LABELS mesh TIMEOUT 600)

# Command-line behaviour of the tools, through their real binaries.
# find_package(dpstream) from a separate project against an installed copy.
add_test(NAME cmake.consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake.consumer PROPERTIES LABELS build TIMEOUT 600)
# The server and tools without the OpenGL client (-DDP_BUILD_CLIENT=OFF): a separate build.
add_test(NAME cmake.no_client COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/no_client.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake.no_client PROPERTIES LABELS build TIMEOUT 1200)

add_test(NAME cli.tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_tools.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.tools PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cli.mesh_tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mesh_tools.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.mesh_tools PROPERTIES LABELS cli TIMEOUT 300)

# Headless OpenGL render tests (EGL; llvmpipe without a GPU). Not run under the
# sanitizers (Mesa's driver is not instrumented), so labelled `render`, not `unit`.
add_executable(dp_render_tests render/test_render.cpp)
target_link_libraries(dp_render_tests PRIVATE dp_render dp_builder dp_simplify GTest::gtest_main)
gtest_discover_tests(dp_render_tests PROPERTIES LABELS render TIMEOUT 300 DISCOVERY_TIMEOUT 60)
# The libraries include only their own headers and those of the layers below.
add_test(NAME cli.layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.layers PROPERTIES LABELS cli TIMEOUT 120)
add_test(NAME cli.up_axis COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_up_axis.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.up_axis PROPERTIES LABELS "cli;render" TIMEOUT 300)
# One thread and two build the same store, bytes and all.
add_test(NAME cli.threads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_threads.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.threads PROPERTIES LABELS cli TIMEOUT 600)
add_test(NAME cli.progress COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_progress.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.progress PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cli.view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_view.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.view PROPERTIES LABELS "cli;render" TIMEOUT 300)
# Every figure in README.md that names a command, rerun (the cheap ones) and compared.
add_test(NAME cli.readme_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_readme.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.readme_figures PROPERTIES LABELS cli TIMEOUT 300)

# Server and receiver end to end over loopback (in-process, bounded in time).
file(GLOB stream_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stream/*.cpp)
add_executable(dp_stream_tests ${stream_sources})
target_link_libraries(dp_stream_tests PRIVATE dp_server dp_net dp_builder GTest::gtest_main)
gtest_discover_tests(dp_stream_tests PROPERTIES LABELS stream TIMEOUT 60 DISCOVERY_TIMEOUT 60)
add_test(NAME stream.dpserve COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_dpserve.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.dpserve PROPERTIES LABELS stream TIMEOUT 300)
# TLS and access tokens: dpserve with a test CA's certificate, refusals named.
add_test(NAME stream.access COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_access.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.access PROPERTIES LABELS stream TIMEOUT 300)
# dpserve replicas behind nginx's TCP load balancer (the test starts nginx itself).
add_test(NAME stream.replicas COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_replicas.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.replicas PROPERTIES LABELS stream TIMEOUT 300)
add_test(NAME stream.view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_view_stream.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.view PROPERTIES LABELS stream TIMEOUT 300)
# dpview --url and dpfetch --url against a real nginx the test starts on loopback.
add_test(NAME stream.http COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_http.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.http PROPERTIES LABELS stream TIMEOUT 300)
# A hierarchy streamed by its cut: equals the local cut, no hole once whole, memory budget, far camera.
add_test(NAME stream.cut COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_view_cut.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.cut PROPERTIES LABELS stream TIMEOUT 600)
# The window under an Xvfb the test starts: streamed pictures, keys, title.
add_test(NAME stream.window COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stream/test_view_window.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stream.window PROPERTIES LABELS "stream;window" TIMEOUT 300)

# Bounded libFuzzer runs of every fuzz target (clang build in build-fuzz/), two
# at a time: run alone, so the fuzzers have both cores and slow nothing else.
add_test(NAME fuzz.libfuzzer_45s COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz 45)
set_tests_properties(fuzz.libfuzzer_45s PROPERTIES LABELS "fuzz" RUN_SERIAL TRUE TIMEOUT 1500)

add_subdirectory(fuzz)
add_subdirectory(bench)

# Stress: numerical robustness (one gtest binary) and faults through the real binaries (loopback only).
file(GLOB stress_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stress/*.cpp)
add_executable(dp_stress_tests ${stress_sources})
target_link_libraries(dp_stress_tests PRIVATE dp_builder dp_simplify GTest::gtest_main)
gtest_discover_tests(dp_stress_tests PROPERTIES LABELS stress TIMEOUT 300 DISCOVERY_TIMEOUT 60)
add_test(NAME stress.faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stress/test_faults.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(stress.faults PROPERTIES LABELS stress TIMEOUT 300)
