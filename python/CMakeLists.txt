# The Python module `exmo` (docs/python.md): a thin pybind11 binding of the public API, built into
# ${PROJECT_BINARY_DIR}/python/exmo/ (importable with PYTHONPATH=build/python) and installed into
# the interpreter's platform site-packages.

set(EXMO_PYTHON_TESTS test_kinematics test_plan test_simulate test_errors test_examples test_install
    test_package test_site test_fences)
# python/tests/test_pip.py, one ctest test per case: `pip install .` packaging this build tree's
# module (seconds), and building its own in the source's build-pip/ as a user's does (label slow:
# its first run compiles the library).
set(EXMO_PIP_TESTS from_the_build_tree fresh_build)

if(NOT EXMO_BUILD_PYTHON)
  # Without pybind11 there is no module: the tests say so and are skipped, not failed.
  set(reason "pybind11 not found")
  if(EXMO_PYBIND11_FOUND AND EXMO_SANITIZE)
    set(reason "a sanitized build")
  elseif(EXMO_PYBIND11_FOUND)
    set(reason "EXMO_BUILD_PYTHON is OFF")
  endif()
  if(EXMO_BUILD_TESTS)
    foreach(test ${EXMO_PYTHON_TESTS})
      add_test(NAME Python.${test}
        COMMAND "${CMAKE_COMMAND}" -E echo "SKIPPED: the Python module is not built (${reason})")
      set_tests_properties(Python.${test} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
    endforeach()
    foreach(test ${EXMO_PIP_TESTS})
      add_test(NAME Python.test_pip.${test}
        COMMAND "${CMAKE_COMMAND}" -E echo "SKIPPED: the Python module is not built (${reason})")
      set_tests_properties(Python.test_pip.${test} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
    endforeach()
  endif()
  return()
endif()

if(NOT EXMO_PYBIND11_FOUND)
  message(FATAL_ERROR "EXMO_BUILD_PYTHON is ON but pybind11 (or Python's headers) was not found: "
                      "`make deps` installs them, or configure with -DEXMO_BUILD_PYTHON=OFF")
endif()

set(EXMO_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/exmo")

pybind11_add_module(_exmo
  src/module.cpp
  src/kinematics.cpp
  src/planning.cpp
  src/site.cpp)
target_link_libraries(_exmo PRIVATE exmo::exmo)
target_compile_options(_exmo PRIVATE ${EXMO_WARNINGS})
target_compile_definitions(_exmo PRIVATE EXMO_VERSION="${PROJECT_VERSION}")
set_target_properties(_exmo PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EXMO_PYTHON_PACKAGE_DIR}")

# The pure-Python part of the package, copied beside the module.
set(EXMO_PYTHON_FILES __init__.py __init__.pyi py.typed)
set(copied "")
foreach(file ${EXMO_PYTHON_FILES})
  add_custom_command(OUTPUT "${EXMO_PYTHON_PACKAGE_DIR}/${file}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/exmo/${file}"
            "${EXMO_PYTHON_PACKAGE_DIR}/${file}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/exmo/${file}"
    COMMENT "Copying python/exmo/${file}")
  list(APPEND copied "${EXMO_PYTHON_PACKAGE_DIR}/${file}")
endforeach()
add_custom_target(exmo_python_files ALL DEPENDS ${copied})
add_dependencies(_exmo exmo_python_files)

# Python's platform site-packages, relative to the install prefix when it lies inside it (so that
# `cmake --install --prefix DIR` puts the package under DIR too).
if(NOT DEFINED EXMO_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE site_packages OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(site_packages STREQUAL "")
    set(site_packages "${Python3_SITEARCH}")
  endif()
  file(RELATIVE_PATH relative "${CMAKE_INSTALL_PREFIX}" "${site_packages}")
  if(NOT relative MATCHES "^\\.\\.")
    set(site_packages "${relative}")
  endif()
  set(EXMO_PYTHON_INSTALL_DIR "${site_packages}" CACHE PATH
      "Where `cmake --install` puts the Python package exmo")
endif()
install(TARGETS _exmo LIBRARY DESTINATION "${EXMO_PYTHON_INSTALL_DIR}/exmo")
foreach(file ${EXMO_PYTHON_FILES})
  install(FILES "exmo/${file}" DESTINATION "${EXMO_PYTHON_INSTALL_DIR}/exmo")
endforeach()

# pytest, one ctest test per file of python/tests (and the examples/python scripts), against the
# module in the build tree and the CLI beside it.
set(environment "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
list(APPEND environment "EXMO_CLI=$<TARGET_FILE:exmo_cli>;EXMO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
list(APPEND environment "EXMO_BUILD_DIR=${PROJECT_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}")
set(timeout 300)
if(EXMO_SANITIZE)
  # A sanitized module (-DEXMO_SANITIZE=ON -DEXMO_BUILD_PYTHON=ON) loads into an uninstrumented
  # interpreter only with the ASan runtime preloaded, and libstdc++ with it (ASan intercepts its
  # __cxa_throw); the interpreter's own allocations are not checked for leaks.
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE stdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND environment "LD_PRELOAD=${asan}:${stdcxx};ASAN_OPTIONS=detect_leaks=0")
  set(timeout 1500)
endif()
if(EXMO_BUILD_TESTS)
  foreach(test ${EXMO_PYTHON_TESTS})
    add_test(NAME Python.${test}
      COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
              "${CMAKE_CURRENT_SOURCE_DIR}/tests/${test}.py"
      WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
    set_tests_properties(Python.${test} PROPERTIES TIMEOUT ${timeout} ENVIRONMENT "${environment}")
  endforeach()
  if(NOT EXMO_SANITIZE)
    # Both pip-install the source tree, whose build-pip/ setuptools writes: one at a time.
    foreach(test ${EXMO_PIP_TESTS})
      add_test(NAME Python.test_pip.${test}
        COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_pip.py::test_${test}"
        WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
      set_tests_properties(Python.test_pip.${test} PROPERTIES TIMEOUT 300 RESOURCE_LOCK pip
                           ENVIRONMENT "${environment}")
    endforeach()
    set_tests_properties(Python.test_pip.fresh_build PROPERTIES TIMEOUT 3600 LABELS slow)
  endif()
endif()
