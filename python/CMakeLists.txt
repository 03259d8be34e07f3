# The Python package: the _hedge extension (pybind11) next to hedge/*.py in build/python/hedge,
# so `PYTHONPATH=build/python python3 -c 'import hedge'` works from the build tree.

if(NOT pybind11_FOUND)
  message(FATAL_ERROR "HEDGE_BUILD_PYTHON needs pybind11 (Debian: pybind11-dev python3-pybind11, "
                      "as tools/install-deps installs), or configure with -DHEDGE_BUILD_PYTHON=OFF")
endif()

pybind11_add_module(_hedge MODULE src/module.cc src/plan_bindings.cc src/scenario_bindings.cc
  src/schedule_bindings.cc src/mission_bindings.cc src/online_bindings.cc src/sweep_bindings.cc)
target_link_libraries(_hedge PRIVATE hedge::hedge glog::glog)
target_compile_options(_hedge PRIVATE -Wall -Wextra -Wpedantic)
# The scenario's field tables (src/model/scenario_fields.h) drive its attributes and to_dict.
target_include_directories(_hedge PRIVATE ${PROJECT_SOURCE_DIR}/src)
set(HEDGE_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/hedge)
set_target_properties(_hedge PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HEDGE_PYTHON_PACKAGE_DIR})

# Copied at build time (not configure time) so that editing a .py file and rebuilding is enough.
set(HEDGE_PYTHON_SOURCES
  hedge/__init__.py
  hedge/campaign.py
)
set(copied)
foreach(file IN LISTS HEDGE_PYTHON_SOURCES)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file}
            ${PROJECT_BINARY_DIR}/python/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    COMMENT "Copying python/${file}")
  list(APPEND copied ${PROJECT_BINARY_DIR}/python/${file})
endforeach()
add_custom_target(hedge_python_files ALL DEPENDS ${copied})
add_dependencies(_hedge hedge_python_files)

# Installed where the interpreter looks: lib/pythonX.Y/dist-packages under the prefix on Debian
# (with the default prefix /usr/local that is on /usr/bin/python3's sys.path),
# lib/pythonX.Y/site-packages elsewhere. Relative, so `cmake --install --prefix DIR` follows.
if(HEDGE_INSTALL)
if(NOT DEFINED HEDGE_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import sys, sysconfig; d = 'dist-packages' if 'dist-packages' in sysconfig.get_path('platlib') else 'site-packages'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{d}', end='')"
    OUTPUT_VARIABLE hedge_python_default_dir RESULT_VARIABLE hedge_python_status)
  if(NOT hedge_python_status EQUAL 0)
    message(FATAL_ERROR "cannot ask ${Python_EXECUTABLE} for its package directory")
  endif()
  set(HEDGE_PYTHON_INSTALL_DIR ${hedge_python_default_dir} CACHE STRING
      "Where cmake --install puts the hedge Python package, relative to CMAKE_INSTALL_PREFIX")
endif()
install(TARGETS _hedge LIBRARY DESTINATION ${HEDGE_PYTHON_INSTALL_DIR}/hedge)
install(FILES ${HEDGE_PYTHON_SOURCES} DESTINATION ${HEDGE_PYTHON_INSTALL_DIR}/hedge)
endif()

if(HEDGE_BUILD_TESTS)
  # pytest, one ctest entry per file so that `ctest -j` runs them side by side.
  foreach(name api campaign dask mission render sweep)
    add_test(NAME python_${name}_test
      COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
              HEDGE=$<TARGET_FILE:hedge_cli> SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios
              PYTHONDONTWRITEBYTECODE=1 HEDGE_BUILD_DIR=${PROJECT_BINARY_DIR}
              HEDGE_PYTHON_INSTALL_DIR=$<$<BOOL:${HEDGE_INSTALL}>:${HEDGE_PYTHON_INSTALL_DIR}>
              ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
              ${PROJECT_SOURCE_DIR}/tests/python/test_${name}.py)
    set_tests_properties(python_${name}_test PROPERTIES LABELS python)
  endforeach()
  set_tests_properties(python_dask_test PROPERTIES TIMEOUT 120)
endif()
