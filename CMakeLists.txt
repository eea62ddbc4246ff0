cmake_minimum_required(VERSION 3.22)
project(exmo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(EXMO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EXMO_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(EXMO_BUILD_EXAMPLES "Build the numbered examples in examples/cpp" ON)
option(EXMO_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(EXMO_FUZZ "Build the libFuzzer targets in fuzz/ (clang; `make fuzz`)" OFF)
# Off, only the library and the Python module are built: what `pip install .` builds (setup.py),
# without the desk and so without Vite (the report's uPlot is still embedded into the library).
option(EXMO_BUILD_CLI "Build the command line and server `exmo` (the desk needs web/node_modules)" ON)
if(NOT EXMO_BUILD_CLI AND (EXMO_BUILD_TESTS OR EXMO_FUZZ))
  message(FATAL_ERROR "the tests and the fuzz targets need the CLI: configure with "
                      "-DEXMO_BUILD_TESTS=OFF -DEXMO_FUZZ=OFF, or -DEXMO_BUILD_CLI=ON")
endif()

# The Python binding (python/, docs/python.md), on when pybind11 is found. Its interpreter is
# Debian's, for which `make deps` installs numpy and pytest, unless -DPython3_EXECUTABLE says.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
set(EXMO_PYBIND11_FOUND OFF)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
  set(EXMO_PYBIND11_FOUND ${pybind11_FOUND})
endif()
# A sanitized module cannot be loaded into an interpreter that is not (`make check`), so there
# the default is off.
set(EXMO_PYTHON_DEFAULT ${EXMO_PYBIND11_FOUND})
if(EXMO_SANITIZE)
  set(EXMO_PYTHON_DEFAULT OFF)
endif()
option(EXMO_BUILD_PYTHON "Build the Python module exmo (needs pybind11)" ${EXMO_PYTHON_DEFAULT})
if(EXMO_BUILD_PYTHON)
  # The static layers are linked into the module, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(urdfdom REQUIRED)
# The XML parser urdfdom reads with: the URDF's joints are checked with it before urdfdom links them.
find_library(EXMO_TINYXML tinyxml REQUIRED)
# LandXML design surfaces (src/io/landxml.cpp).
find_package(pugixml REQUIRED)

set(EXMO_WARNINGS -Wall -Wextra -Wpedantic)
if(EXMO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(EXMO_FUZZ)
  # Everything instrumented for libFuzzer's coverage; the targets alone link its main().
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Presets are found first in the source tree (for a build tree), then where they are installed.
set(EXMO_PRESET_DIRS "${PROJECT_SOURCE_DIR}/machines:${CMAKE_INSTALL_FULL_DATADIR}/exmo/machines")

include(cmake/report.cmake)
if(EXMO_BUILD_CLI)
  include(cmake/web.cmake)
  include(cmake/schema.cmake)
endif()

# The library in four layers (docs/architecture.md), each a target with its own folders
# src/<layer>/ and include/exmo/<layer>/. The link dependencies are the only way one layer
# reaches another: core <- methods, core <- sim, {core, methods, sim} <- io. exmo::exmo is all
# four.
function(exmo_layer layer)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS src/${layer}/*.cpp)
  add_library(exmo_${layer} STATIC ${sources} ${ARGN})
  add_library(exmo::${layer} ALIAS exmo_${layer})
  target_include_directories(exmo_${layer} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(exmo_${layer} PRIVATE ${EXMO_WARNINGS})
  set_target_properties(exmo_${layer} PROPERTIES EXPORT_NAME ${layer})
endfunction()

exmo_layer(core)
target_link_libraries(exmo_core PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)

exmo_layer(methods)
target_link_libraries(exmo_methods PUBLIC exmo_core PRIVATE fmt::fmt)

exmo_layer(sim)
target_link_libraries(exmo_sim PUBLIC exmo_core PRIVATE fmt::fmt)

exmo_layer(io ${EXMO_REPORT_ASSETS_SOURCE})
target_link_libraries(exmo_io PUBLIC exmo_core exmo_methods exmo_sim nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt urdfdom::urdfdom_model ${EXMO_TINYXML} pugixml::pugixml)
target_compile_definitions(exmo_io PRIVATE EXMO_PRESET_DIRS="${EXMO_PRESET_DIRS}")

add_library(exmo INTERFACE)
add_library(exmo::exmo ALIAS exmo)
target_link_libraries(exmo INTERFACE exmo_core exmo_methods exmo_sim exmo_io)

if(EXMO_BUILD_CLI)
  # The CLI's and the server's code, in a library of its own so that the tests can serve from it.
  file(GLOB EXMO_APP_SOURCES CONFIGURE_DEPENDS apps/exmo/*.cpp)
  list(REMOVE_ITEM EXMO_APP_SOURCES "${PROJECT_SOURCE_DIR}/apps/exmo/main.cpp")
  add_library(exmo_app STATIC ${EXMO_APP_SOURCES} ${EXMO_WEB_ASSETS_SOURCE}
    ${EXMO_SCHEMA_ASSETS_SOURCE})
  target_include_directories(exmo_app PUBLIC ${PROJECT_SOURCE_DIR}/apps/exmo)
  target_link_libraries(exmo_app PUBLIC exmo::exmo nlohmann_json::nlohmann_json
    PRIVATE fmt::fmt Boost::headers Threads::Threads)
  target_compile_options(exmo_app PRIVATE ${EXMO_WARNINGS})

  # The command line: one file per subcommand in apps/exmo/cli/.
  file(GLOB EXMO_CLI_SOURCES CONFIGURE_DEPENDS apps/exmo/cli/*.cpp)
  add_executable(exmo_cli apps/exmo/main.cpp ${EXMO_CLI_SOURCES})
  set_target_properties(exmo_cli PROPERTIES OUTPUT_NAME exmo RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_link_libraries(exmo_cli PRIVATE exmo_app CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
  target_compile_options(exmo_cli PRIVATE ${EXMO_WARNINGS})
  target_compile_definitions(exmo_cli PRIVATE EXMO_VERSION="${PROJECT_VERSION}")
endif()

include(cmake/install.cmake)
include(cmake/docs.cmake)

if(EXMO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE EXMO_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(exmo_tests ${EXMO_TEST_SOURCES})
  target_link_libraries(exmo_tests PRIVATE exmo::exmo exmo_app Boost::headers Threads::Threads GTest::gtest_main
    nlohmann_json::nlohmann_json fmt::fmt yaml-cpp)
  target_compile_options(exmo_tests PRIVATE ${EXMO_WARNINGS})
  target_compile_definitions(exmo_tests PRIVATE
    EXMO_CLI_PATH="$<TARGET_FILE:exmo_cli>"
    EXMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EXMO_VERSION="${PROJECT_VERSION}")
  add_dependencies(exmo_tests exmo_cli)
  include(GoogleTest)
  gtest_discover_tests(exmo_tests DISCOVERY_TIMEOUT 60)
  # The server's long stress (tests/test_server_hardening.cpp), only with ctest -L slow.
  add_test(NAME server_stress COMMAND exmo_tests --gtest_filter=ServerStress.*)
  set_tests_properties(server_stress PROPERTIES LABELS slow ENVIRONMENT EXMO_STRESS=1 TIMEOUT 1800)
  exmo_add_report_browser_test()
  exmo_add_web_browser_test()
  exmo_add_schema_test()
  exmo_add_consumer_test()
  exmo_add_docs_test()
  add_subdirectory(fuzz)
elseif(EXMO_FUZZ)
  add_subdirectory(fuzz)
endif()

if(EXMO_BUILD_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()

add_subdirectory(python)

if(EXMO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB_RECURSE EXMO_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  # bench/quality/ holds programs of their own, with their own main(), not Google Benchmarks.
  list(FILTER EXMO_BENCH_SOURCES EXCLUDE REGEX "/bench/quality/")
  add_executable(exmo_bench ${EXMO_BENCH_SOURCES})
  target_link_libraries(exmo_bench PRIVATE exmo::exmo benchmark::benchmark_main)
  target_compile_options(exmo_bench PRIVATE ${EXMO_WARNINGS})
  # The fences benchmark plans the bundled examples.
  target_compile_definitions(exmo_bench PRIVATE EXMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  # How close each method's planned duration comes to a lower bound on its own path
  # (docs/performance.md, "Planned durations against a lower bound").
  # Random programs with random fences: refused naming a fence, or clear at 1 ms (docs/fences.md).
  add_executable(exmo_fence_audit bench/quality/fence_audit.cpp)
  target_link_libraries(exmo_fence_audit PRIVATE exmo::exmo fmt::fmt)
  target_compile_options(exmo_fence_audit PRIVATE ${EXMO_WARNINGS})
  add_executable(exmo_duration_bounds bench/quality/duration_bounds.cpp)
  target_link_libraries(exmo_duration_bounds PRIVATE exmo::exmo fmt::fmt)
  target_compile_options(exmo_duration_bounds PRIVATE ${EXMO_WARNINGS})
  if(EXMO_BUILD_TESTS)
    # A short fixed-seed run: it plans, and no plan beats a bound that holds it (--check).
    add_test(NAME DurationBounds.Smoke
      COMMAND exmo_duration_bounds --count 5 --seed 1 --check)
    set_tests_properties(DurationBounds.Smoke PROPERTIES TIMEOUT 60)
    # A short fixed-seed run: no plan crosses a fence at 1 ms (--check).
    add_test(NAME FenceAudit.Smoke COMMAND exmo_fence_audit --count 3 --seed 1 --check)
    set_tests_properties(FenceAudit.Smoke PROPERTIES TIMEOUT 120)
  endif()
endif()
