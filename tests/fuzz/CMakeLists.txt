# Fuzz targets: each fuzz_<name>.cpp defines LLVMFuzzerTestOneInput.
#
# Every build links each target with replay_main.cpp into dp_fuzz_replay_<name>;
# ctest fuzz.replay.<name> (labels unit and fuzz, so the sanitizer pass runs it
# too) replays its committed corpus, tests/fuzz/corpus_<name>/, and the seeds
# dp_fuzz_seeds generates into seeds/<name>/. An input a fuzzer crashed on,
# committed to corpus_<name>/, stays a regression test with any compiler.
#
# With -DDP_FUZZ=ON (clang; scripts/fuzz configures build-fuzz/ so) each is
# also a libFuzzer binary, dp_fuzz_<name>, which scripts/fuzz runs for a
# bounded time from the same corpora.

add_executable(dp_fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(dp_fuzz_seeds PRIVATE dp_builder dp_protocol)

set(dp_fuzz_seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_test(NAME fuzz.seeds
         COMMAND bash -c "rm -rf '${dp_fuzz_seed_dir}' && '$<TARGET_FILE:dp_fuzz_seeds>' '${dp_fuzz_seed_dir}'")
set_tests_properties(fuzz.seeds PROPERTIES LABELS "unit;fuzz" FIXTURES_SETUP dp_fuzz_seeds TIMEOUT 300)

# dp_fuzz_target(NAME [GENERATED] LIBS...): GENERATED when dp_fuzz_seeds writes seeds for it.
function(dp_fuzz_target name)
  cmake_parse_arguments(arg "GENERATED" "" "" ${ARGN})
  set(corpora ${CMAKE_CURRENT_SOURCE_DIR}/corpus_${name})
  if(arg_GENERATED)
    list(APPEND corpora ${dp_fuzz_seed_dir}/${name})
  endif()
  add_executable(dp_fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(dp_fuzz_replay_${name} PRIVATE ${arg_UNPARSED_ARGUMENTS})
  add_test(NAME fuzz.replay.${name} COMMAND dp_fuzz_replay_${name} ${corpora})
  set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS "unit;fuzz" FIXTURES_REQUIRED dp_fuzz_seeds TIMEOUT 300)
  if(DP_FUZZ)
    add_executable(dp_fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(dp_fuzz_${name} PRIVATE ${arg_UNPARSED_ARGUMENTS})
    target_link_options(dp_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

if(DP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DP_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14")
endif()
dp_fuzz_target(frame dp_protocol)
dp_fuzz_target(chunk_decoder GENERATED dp_codec)
dp_fuzz_target(model_bpt GENERATED dp_surface)
dp_fuzz_target(model_obj GENERATED dp_surface)
dp_fuzz_target(store GENERATED dp_codec)
dp_fuzz_target(session GENERATED dp_server dp_builder)
dp_fuzz_target(mesh_ply dp_mesh)
dp_fuzz_target(mesh_off dp_mesh)
dp_fuzz_target(mesh_stl dp_mesh)
dp_fuzz_target(mesh_xyz dp_mesh)
dp_fuzz_target(mesh_las dp_mesh)
dp_fuzz_target(mesh_obj dp_mesh)
dp_fuzz_target(http_response dp_http)
dp_fuzz_target(clip_table dp_store)
