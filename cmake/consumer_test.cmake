# The consumer test (cmake/install.cmake): install exmo into PREFIX, build CONSUMER_SOURCE
# against it with find_package(exmo), and run it on the installed preset.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE output
                  ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${ARGN}\nexited with ${status}:\n${output}${errors}")
  endif()
  set(output "${output}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${CONSUMER_BUILD}")
run("${CMAKE_COMMAND}" --install "${EXMO_BUILD_DIR}" --prefix "${PREFIX}")
foreach(installed include/exmo/core/kinematics.hpp share/exmo/machines/exact.yaml)
  if(NOT EXISTS "${PREFIX}/${installed}")
    message(FATAL_ERROR "the install tree has no ${installed}")
  endif()
endforeach()
run("${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE}" -B "${CONSUMER_BUILD}" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${PREFIX}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    "-DCMAKE_CXX_FLAGS=${CONSUMER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_FLAGS}"
    -DCMAKE_BUILD_TYPE=Release)
if(NOT output MATCHES "exmo [0-9.]+ from ${PREFIX}")
  message(FATAL_ERROR "the consumer did not find the installed exmo:\n${output}")
endif()
run("${CMAKE_COMMAND}" --build "${CONSUMER_BUILD}")
run("${CONSUMER_BUILD}/consumer" "${PREFIX}/share/exmo/machines/exact.yaml")
message("${output}")
if(NOT output MATCHES "eXact arm: tip \\(2\\.207879, 0\\.127090\\) m")
  message(FATAL_ERROR "unexpected consumer output:\n${output}")
endif()
