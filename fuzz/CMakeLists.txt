# Fuzz targets (docs/robustness.md): one LLVMFuzzerTestOneInput per reader
# and depth. With -DHEDGE_BUILD_FUZZERS=ON (clang; tools/fuzz) each is a libFuzzer executable
# TARGET_fuzzer; the top-level CMakeLists.txt then compiles everything with coverage feedback
# (-fsanitize=fuzzer-no-link) and these add libFuzzer's driver. Otherwise each is TARGET_replay,
# the target with replay_main.cc, which any compiler builds. Either way the ctest entry
# fuzz_replay_TARGET runs every committed corpus and regression input through it once.
set(HEDGE_FUZZ_TARGETS
  scenario_parse
  scenario_deep
  plan_parse
  plan_deep
  failure_times_parse
  mission_parse
)
if(NOT HEDGE_BUILD_FUZZERS)
  add_library(hedge_fuzz_replay_main OBJECT replay_main.cc)
  target_compile_options(hedge_fuzz_replay_main PRIVATE ${HEDGE_WARNINGS})
endif()
foreach(target IN LISTS HEDGE_FUZZ_TARGETS)
  set(inputs)
  foreach(dir IN ITEMS corpus regressions)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${target})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${target})
    endif()
  endforeach()
  if(HEDGE_BUILD_FUZZERS)
    set(exe ${target}_fuzzer)
    add_executable(${exe} ${target}.cc)
    target_compile_options(${exe} PRIVATE ${HEDGE_WARNINGS} -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    # -runs=0: run the given inputs once and stop, no fuzzing.
    set(replay_command ${exe} -runs=0 ${inputs})
  else()
    set(exe ${target}_replay)
    add_executable(${exe} ${target}.cc $<TARGET_OBJECTS:hedge_fuzz_replay_main>)
    target_compile_options(${exe} PRIVATE ${HEDGE_WARNINGS})
    set(replay_command ${exe} ${inputs})
  endif()
  # The parse targets of readers below the figures need only the model and the readers.
  if(target MATCHES "^(failure_times|mission)_parse$")
    target_link_libraries(${exe} PRIVATE hedge::io)
  else()
    target_link_libraries(${exe} PRIVATE hedge::hedge)
  endif()
  if(HEDGE_BUILD_TESTS AND inputs)
    add_test(NAME fuzz_replay_${target} COMMAND ${replay_command})
    # Ceres' glog warnings are noise in the log.
    set_tests_properties(fuzz_replay_${target} PROPERTIES ENVIRONMENT GLOG_minloglevel=2 LABELS fuzz)
  endif()
endforeach()
