# Fuzz targets of the parsers (docs/reliability.md):
#   vehicle_fuzz   a vehicle file (TOML), then the model at a few states
#   scenario_fuzz  a scenario file with its vehicle, then a few closed-loop samples
#   qp_fuzz        a JSON QP file, then both solvers
#   campaign_fuzz  a campaign file with its base scenario, the campaign.json round trip, run 0
#   trajectory_fuzz a reference trajectory CSV through a fixed scenario
#   runs_fuzz      a campaign's runs.csv, written and read again
# Every build makes a plain replay driver per target (uuvmpc_replay_<target>, any compiler) and
# the ctest test fuzz.replay.<target>, which runs the target on its seed corpus and crash
# reproducers (fuzz/corpus/<target>/). With UUVMPC_BUILD_FUZZERS (the `fuzz` preset: clang,
# -fsanitize=fuzzer,address,undefined) it also makes the libFuzzer binaries uuvmpc_fuzz_<target>;
# scripts/fuzz.sh builds and runs them.
option(UUVMPC_BUILD_FUZZERS "Build the libFuzzer targets (needs clang and libFuzzer)" OFF)

set(UUVMPC_FUZZ_TARGETS vehicle scenario qp campaign trajectory runs)
foreach(target IN LISTS UUVMPC_FUZZ_TARGETS)
  add_executable(uuvmpc_replay_${target} ${target}_fuzz.cpp replay_main.cpp)
  target_link_libraries(uuvmpc_replay_${target} PRIVATE uuvmpc::io uuvmpc_warnings)
  target_compile_definitions(uuvmpc_replay_${target} PRIVATE
    UUVMPC_FUZZ_VEHICLE="${PROJECT_SOURCE_DIR}/vehicles/jiaolong.toml")
  if(UUVMPC_BUILD_TESTS)
    add_test(NAME fuzz.replay.${target}
             COMMAND uuvmpc_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz.replay.${target} PROPERTIES LABELS fuzz)
  endif()
  if(UUVMPC_BUILD_FUZZERS)
    add_executable(uuvmpc_fuzz_${target} ${target}_fuzz.cpp)
    target_link_libraries(uuvmpc_fuzz_${target} PRIVATE uuvmpc::io)
    target_compile_definitions(uuvmpc_fuzz_${target} PRIVATE
      UUVMPC_FUZZ_VEHICLE="${PROJECT_SOURCE_DIR}/vehicles/jiaolong.toml")
    target_compile_options(uuvmpc_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(uuvmpc_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
