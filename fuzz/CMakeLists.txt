# libFuzzer targets (README "Robustness"); built with -DHEDGE_BUILD_FUZZERS=ON and clang, run
# with tools/fuzz. The top-level CMakeLists.txt compiles everything with coverage feedback
# (-fsanitize=fuzzer-no-link); these executables add libFuzzer's driver.
add_executable(scenario_fuzzer scenario_fuzzer.cc)
target_compile_options(scenario_fuzzer PRIVATE -Wall -Wextra -fsanitize=fuzzer)
target_link_options(scenario_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(scenario_fuzzer PRIVATE hedge::hedge)
