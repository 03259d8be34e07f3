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

# The README's mission figure's data (docs/mission_growth.png): the field trial as the team
# grows, exact where the tree can be listed, online Monte Carlo beyond; drawn by
# bench/approximate_study.py.
add_executable(team_growth team_growth.cc)
target_link_libraries(team_growth PRIVATE hedge::hedge)
target_compile_options(team_growth PRIVATE ${HEDGE_WARNINGS})

# The field trial as a scenario file, for the CLI and Python measurements (docs/benchmarks.md
# "Online Monte Carlo").
add_executable(field_trial_scenario field_trial_scenario.cc)
target_link_libraries(field_trial_scenario PRIVATE hedge::hedge fmt::fmt)
target_compile_options(field_trial_scenario PRIVATE ${HEDGE_WARNINGS})
