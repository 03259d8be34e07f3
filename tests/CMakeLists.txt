find_package(doctest REQUIRED)

# One executable per module so a failure names its module; all share doctest's main.
add_library(hedge_test_main OBJECT test_main.cc)
target_link_libraries(hedge_test_main PUBLIC doctest::doctest)

set(HEDGE_TESTS
  scenario_test
  belief_tree_test
  assignment_test
  evaluate_test
  leaf_rules_test
  planner_test
  planner_internals_test
  brute_force_test
  multi_robot_search_test
  json_test
  thesis_test
  simulate_test
  baselines_test
  render_test
  degenerate_test
  validation_test
  stop_condition_test
  schedule_test
  enum_names_test
  plan_values_test
  bound_test
  approximate_test
  mission_test
  scenario_fields_test
  limits_test
  plan_roundtrip_test
  failure_times_test
  mission_state_test
  online_simulate_test
  failure_rate_test
)
foreach(name IN LISTS HEDGE_TESTS)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE hedge::hedge hedge_test_main doctest::doctest)
  # -Wno-restrict: GCC 12's false positive on `"literal" + std::string&&` (GCC bug 105651).
  target_compile_options(${name} PRIVATE ${HEDGE_WARNINGS} -Wno-restrict)
  target_compile_definitions(${name} PRIVATE HEDGE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  # test_support.h writes scenario files from the private field tables (model/scenario_fields.h).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
# plan_values_test reads tests/data/plan_sample/ and the shipped scenarios by path.
target_compile_definitions(plan_values_test PRIVATE HEDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# leaf_rules_test checks the private leaf rules (src/model/leaf_rules.h) against tests/oracles/.
target_include_directories(leaf_rules_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
# planner_internals_test reaches the planner's private headers ("planner/surrogate.h").
target_include_directories(planner_internals_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The measurement behind RenderOptions::kPerRobotFrom (docs/figures.md): minutes long, so
# render_test skips it and this entry runs it alone.
add_test(NAME render_threshold_test
         COMMAND render_test --no-skip "--test-case=RenderPlan: the per-robot threshold*")
# render_test decodes the PNGs it makes with Cairo itself.
target_link_libraries(render_test PRIVATE PkgConfig::CAIRO)
# ... and draws figures on recording canvases, through the private render/ headers.
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
# limits_test plans BM_PlanManyRobots' own scenarios (bench/families.h, header-only).
target_include_directories(limits_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)

# The CLI is tested as a user runs it: exit codes and messages on good and bad files.
add_test(NAME cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
# Issue 13's figure and sweep options through the CLI.
add_test(NAME figure_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/figure_cli_test.sh)
# Issue 7 through the CLI: broken files exit 1 naming the field, limits name size and limit.
add_test(NAME robustness_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/robustness_cli_test.sh)
# Packaging: an installed hedge is found by find_package and hedge::core links on its own.
# (Not in sanitizer builds: the consumer is built without the sanitizer runtime.)
if(HEDGE_INSTALL AND NOT HEDGE_SANITIZE)
  add_test(NAME consumer_test
    COMMAND ${CMAKE_COMMAND} -E env BUILD=${PROJECT_BINARY_DIR} SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh)
endif()
# hedge schedule through the CLI: output, JSON, figures, bad input.
# Issue 19's hedge next: orders from a plan and by planning again, bad input, every node.
add_test(NAME next_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/next_cli_test.sh)
add_test(NAME schedule_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/schedule_cli_test.sh)
# Issue 20's limits through the CLI: --max-seconds, --dry-run's estimate, the up-front refusal,
# plan -o, SIGINT in plan, schedule and sweep, the schedule with and without a figure.
add_test(NAME limits_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> DATA=${CMAKE_CURRENT_SOURCE_DIR}/data
          bash ${CMAKE_CURRENT_SOURCE_DIR}/limits_cli_test.sh)

# hedge view in headless Chromium (issue 21): clicks, positions, probabilities, the time slider,
# no console errors. Skipped (exit 77) only when Chromium cannot start.
add_test(NAME viewer_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py $<TARGET_FILE:hedge_cli>
          ${PROJECT_SOURCE_DIR}/scenarios ${CMAKE_CURRENT_BINARY_DIR}/viewer_test)
set_tests_properties(viewer_test PROPERTIES SKIP_RETURN_CODE 77)

# hedge export read back by the libraries users read it with (python3-geojson, python3-yaml).
add_test(NAME export_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/export_test.py)

# hedge simulate --failure-times, --trace and --method through the CLI (issue 19).
add_test(NAME simulate_cli_test
  COMMAND ${CMAKE_COMMAND} -E env HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
          bash ${CMAKE_CURRENT_SOURCE_DIR}/simulate_cli_test.sh)

# The progress bars on a terminal never move back (issue 22): hedge sweep under a pseudo-terminal.
add_test(NAME progress_cli_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/progress_cli_test.py $<TARGET_FILE:hedge_cli>
          ${PROJECT_SOURCE_DIR}/scenarios)

# The code's layout is .clang-format's (issue 23: one style throughout).
add_test(NAME format_check
  COMMAND ${CMAKE_COMMAND} -E env SOURCE=${PROJECT_SOURCE_DIR} bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh)
set_tests_properties(format_check PROPERTIES SKIP_RETURN_CODE 77)

# Labels, one kind per test, so that runs select by kind (`ctest -L unit`, .ci/run):
#   unit     one module against independent reasons, a second or less: the fast edit loop
#   oracle   against an independent reference that takes many plans (the thesis' numbers, stored
#            values, brute-force and multi-start searches, Monte Carlo, schedule scans, every
#            figure of every scenario read back as a reader's tools would)
#   cli      the CLI (and the installed package) driven as a user drives it
#   python   the Python package (python/CMakeLists.txt)
#   browser  pages checked in a real browser (hedge view in headless Chromium)
#   fuzz     the fuzz targets' committed corpora and regressions replayed (fuzz/CMakeLists.txt)
#   study    measurements that report to a file rather than assert (none in ctest today)
#   lint     the sources themselves (format_check)
# A second label, long, marks tests that run for minutes under the sanitizers; .ci/run's
# sanitizer pass leaves them out. A new test must be given a kind here (configure fails).
set_tests_properties(scenario_test belief_tree_test assignment_test evaluate_test leaf_rules_test
  planner_internals_test json_test enum_names_test stop_condition_test validation_test
  degenerate_test scenario_fields_test baselines_test limits_test
  failure_times_test mission_state_test PROPERTIES LABELS unit)
set_tests_properties(plan_values_test thesis_test planner_test simulate_test render_test
  mission_test bound_test approximate_test plan_roundtrip_test
  online_simulate_test failure_rate_test PROPERTIES LABELS oracle)
set_tests_properties(brute_force_test multi_robot_search_test schedule_test render_threshold_test
  PROPERTIES LABELS "oracle;long")
set_tests_properties(cli_test figure_cli_test robustness_cli_test schedule_cli_test next_cli_test
  limits_cli_test simulate_cli_test progress_cli_test PROPERTIES LABELS cli)
set_tests_properties(viewer_test PROPERTIES LABELS browser)
set_tests_properties(format_check PROPERTIES LABELS lint)
set_tests_properties(export_test PROPERTIES LABELS cli)
if(TEST consumer_test)
  set_tests_properties(consumer_test PROPERTIES LABELS cli)
endif()
get_property(hedge_all_tests DIRECTORY PROPERTY TESTS)
foreach(name IN LISTS hedge_all_tests)
  get_test_property(${name} LABELS labels)
  if(NOT labels)
    message(FATAL_ERROR "tests/CMakeLists.txt: test ${name} has no label: give it one of unit, "
                        "oracle, cli, python, browser, fuzz, study, lint (see the table above)")
  endif()
endforeach()
