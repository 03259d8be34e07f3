cmake_minimum_required(VERSION 3.20)
project(hedge VERSION 0.1.0 LANGUAGES CXX)

# Tests and benchmarks default on only when hedge is the top-level project (as fmt does).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(HEDGE_MASTER_PROJECT ON)
else()
  set(HEDGE_MASTER_PROJECT OFF)
endif()
option(HEDGE_BUILD_TESTS "Build hedge's tests" ${HEDGE_MASTER_PROJECT})
option(HEDGE_BUILD_BENCHMARKS "Build hedge's Google Benchmark suite" ${HEDGE_MASTER_PROJECT})
option(HEDGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEDGE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang; see tools/fuzz)" OFF)
option(HEDGE_INSTALL "Generate hedge's install rules" ${HEDGE_MASTER_PROJECT})
# The CLI (tools/) and what only it needs (CLI11, glog); off, hedge builds its libraries alone.
option(HEDGE_BUILD_CLI "Build the hedge command-line tool" ${HEDGE_MASTER_PROJECT})
if(HEDGE_BUILD_TESTS AND NOT HEDGE_BUILD_CLI)
  message(FATAL_ERROR "HEDGE_BUILD_TESTS needs HEDGE_BUILD_CLI (the CLI and Python tests run "
                      "the tool): configure with -DHEDGE_BUILD_TESTS=OFF for the libraries alone")
endif()
# The Python package (python/): on when pybind11 is found. The interpreter is
# -DPython_EXECUTABLE (FindPython's name, which pybind11 uses) or -DPython3_EXECUTABLE;
# without either, Debian's /usr/bin/python3 (a pyenv python3 on PATH does not see Debian's numpy
# and dask).
if(NOT DEFINED Python_EXECUTABLE)
  if(DEFINED Python3_EXECUTABLE)
    set(Python_EXECUTABLE ${Python3_EXECUTABLE} CACHE FILEPATH
        "Python interpreter for the hedge package")
  elseif(EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
        "Python interpreter for the hedge package")
  endif()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
option(HEDGE_BUILD_PYTHON "Build the hedge Python package (needs pybind11)" ${pybind11_FOUND})

# The build type is the including project's business when hedge is a subproject.
if(HEDGE_MASTER_PROJECT AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Warnings for every target of this project (library, CLI, tests, benchmarks), not for
# projects that include it.
set(HEDGE_WARNINGS -Wall -Wextra -Wpedantic)

if(HEDGE_SANITIZE)
  # -O1 -g1 (after, so overriding, the build type's -O2 -g): the sanitizers' recommended level
  # with line tables for their stack traces. It compiles in 60% of the time of -O2 -g and the
  # test suite runs as fast (measured on this project).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HEDGE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HEDGE_BUILD_FUZZERS needs clang for libFuzzer, not "
                        "${CMAKE_CXX_COMPILER_ID}: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage feedback for libFuzzer in every target; fuzz/ links the driver.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
if(HEDGE_BUILD_CLI)
  find_package(CLI11 REQUIRED)
endif()
# The CLI and the Python module quiet Ceres' logging through glog (Ceres links it but does not
# export it); the libraries do not use it.
if(HEDGE_BUILD_CLI OR HEDGE_BUILD_PYTHON)
  find_package(glog REQUIRED)
endif()
# GeographicLib projects geodetic scenarios onto the plane (hedge/frame.h). Debian ships only a
# find module outside CMake's path, so the library and header are found directly.
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/LocalCartesian.hpp REQUIRED)
# Cairo draws the figures (SVG, PNG and PDF from one drawing code); Debian ships no CMake
# config for it, so it comes through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# Three libraries a consumer can pick from, and an umbrella (docs/library.md):
#   hedge::core    the model, planner, evaluator, simulator, baselines, analyses (Eigen, Ceres, fmt)
#   hedge::io      scenario files, plan JSON, atomic files (yaml-cpp, nlohmann-json)
#   hedge::render  the figures (Cairo; writes them through hedge::io's atomic files)
#   hedge::hedge   all three
add_library(hedge_core
  src/model/failure_rate.cc
  src/model/scenario.cc
  src/model/frame.cc
  src/stop_condition.cc
  src/model/belief_tree.cc
  src/model/policy.cc
  src/model/assignment.cc
  src/model/leaf_rules.cc
  src/model/evaluate.cc
  src/model/mission.cc
  src/model/disc_map.cc
  src/model/bound.cc
  src/planner/alternation.cc
  src/planner/coarse_to_fine.cc
  src/planner/estimate.cc
  src/planner/exact_policy.cc
  src/planner/finish_search.cc
  src/planner/parallel.cc
  src/planner/solve.cc
  src/planner/starts.cc
  src/planner/subtree_search.cc
  src/planner/surrogate.cc
  src/planner/interior.cc
  src/planner/approximate.cc
  src/analysis/simulate.cc
  src/analysis/online_simulate.cc
  src/model/baselines.cc
  src/model/online_baselines.cc
  src/model/toward_policy.cc
  src/analysis/sweep.cc
  src/analysis/preference_region.cc
  src/analysis/schedule.cc
  src/analysis/schedule_search.cc
)
add_library(hedge_io
  src/io/scenario_yaml.cc
  src/io/json.cc
  src/io/plan_reader.cc
  src/io/names.cc
  src/io/export.cc
  src/io/failure_times.cc
  src/io/mission_state.cc
  # Atomic file writes (no dependency of their own): the CLI's outputs and render's figures.
  src/io/atomic_file.cc
)
add_library(hedge_render
  src/render/canvas.cc
  src/render/layout.cc
  src/render/preference_shading.cc
  src/render/plan_figure.cc
  src/render/sweep_figure.cc
  src/render/convergence_figure.cc
  src/render/render.cc
  src/render/schedule_figure.cc
)
# The version, from project() above, for the library and the CLI.
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/hedge/version.h @ONLY)
foreach(part IN ITEMS core io render)
  add_library(hedge::${part} ALIAS hedge_${part})
  set_target_properties(hedge_${part} PROPERTIES EXPORT_NAME ${part})
  target_compile_features(hedge_${part} PUBLIC cxx_std_20)
  target_compile_options(hedge_${part} PRIVATE ${HEDGE_WARNINGS})
  target_include_directories(hedge_${part} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  # Private headers live beside their sources and are included by layer: "model/leaf_rules.h".
  target_include_directories(hedge_${part} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # The Python module links these static libraries into a shared object.
  if(HEDGE_BUILD_PYTHON)
    set_target_properties(hedge_${part} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()
target_link_libraries(hedge_core
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE Ceres::ceres Threads::Threads ${GEOGRAPHICLIB_LIBRARY})
target_include_directories(hedge_core SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE_DIR})
target_link_libraries(hedge_io
  PUBLIC hedge_core nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
target_link_libraries(hedge_render
  PUBLIC hedge_core hedge_io
  PRIVATE PkgConfig::CAIRO)
add_library(hedge INTERFACE)
add_library(hedge::hedge ALIAS hedge)
target_link_libraries(hedge INTERFACE hedge_core hedge_io hedge_render)
if(HEDGE_SANITIZE)
  # Sanitizer runtime defaults (with the reason for each), compiled into every executable
  # that links hedge; never installed.
  target_sources(hedge_core INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src/sanitizer_defaults.cc>)
endif()

# hedge view's page (src/render/viewer.html) compiled in as bytes: edits to the page re-run
# CMake (CMAKE_CONFIGURE_DEPENDS), and no C++ string literal holds HTML.
set(HEDGE_VIEWER_HTML ${PROJECT_SOURCE_DIR}/src/render/viewer.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HEDGE_VIEWER_HTML})
file(READ ${HEDGE_VIEWER_HTML} VIEWER_HTML_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," VIEWER_HTML_BYTES "${VIEWER_HTML_HEX}")
configure_file(cmake/viewer_html.cc.in ${PROJECT_BINARY_DIR}/generated/viewer_html.cc @ONLY)
if(HEDGE_BUILD_CLI)
  add_executable(hedge_cli
    tools/hedge_main.cc
    tools/cli_common.cc
    tools/progress_bar.cc
    tools/interrupt.cc
    tools/planning.cc
    tools/plan_command.cc
    tools/simulation_common.cc
    tools/simulate_command.cc
    tools/compare_command.cc
    tools/render_command.cc
    tools/sweep_command.cc
    tools/schedule_command.cc
    tools/view_command.cc
    tools/export_command.cc
    ${PROJECT_BINARY_DIR}/generated/viewer_html.cc
    tools/next_command.cc
  )
  set_target_properties(hedge_cli PROPERTIES OUTPUT_NAME hedge)
  target_compile_options(hedge_cli PRIVATE ${HEDGE_WARNINGS})
  target_link_libraries(hedge_cli PRIVATE hedge::hedge CLI11::CLI11 glog::glog)
endif()

if(HEDGE_INSTALL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# One export set per component, so find_package(hedge COMPONENTS core) needs neither yaml-cpp
# nor Cairo (cmake/hedge-config.cmake.in).
foreach(part IN ITEMS core io render)
  install(TARGETS hedge_${part} EXPORT hedge-${part}-targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT hedge-${part}-targets NAMESPACE hedge:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hedge)
endforeach()
if(HEDGE_BUILD_CLI)
  install(TARGETS hedge_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY include/hedge DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/hedge/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hedge)
configure_package_config_file(cmake/hedge-config.cmake.in
  ${PROJECT_BINARY_DIR}/hedge-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hedge)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hedge-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hedge-config.cmake ${PROJECT_BINARY_DIR}/hedge-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hedge)
endif()

if(HEDGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEDGE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(HEDGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# The fuzz targets: libFuzzer executables in fuzzer builds, replays of their committed inputs
# (ctest) in every build with tests.
if(HEDGE_BUILD_FUZZERS OR HEDGE_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()
