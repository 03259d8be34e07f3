find_package(benchmark REQUIRED)
add_executable(hedge_bench planner_benchmark.cc)
target_link_libraries(hedge_bench PRIVATE hedge::hedge benchmark::benchmark)
