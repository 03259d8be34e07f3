find_package(benchmark REQUIRED)
add_executable(hedge_bench planner_benchmark.cc simulate_benchmark.cc schedule_benchmark.cc
  approximate_benchmark.cc)
target_link_libraries(hedge_bench PRIVATE hedge::hedge benchmark::benchmark)
target_compile_options(hedge_bench PRIVATE ${HEDGE_WARNINGS})
target_compile_definitions(hedge_bench PRIVATE HEDGE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

# Draws the log-log scaling figure of docs/benchmarks.md from hedge_bench's JSON output.
add_executable(plot_scaling plot_scaling.cc)
target_compile_options(plot_scaling PRIVATE ${HEDGE_WARNINGS})
target_link_libraries(plot_scaling PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::CAIRO)
