# Runs an example and fails unless it exits 0 and its output matches EXPECTED (a regex).
#
#   cmake -DEXAMPLE=path -DARGUMENTS="a;b" -DEXPECTED=regex -P run_example.cmake
execute_process(COMMAND "${EXAMPLE}" ${ARGUMENTS}
  RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE errors)
message("${output}${errors}")
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${EXAMPLE} exited with ${status}")
endif()
string(REPLACE "\n" " " one_line "${output}")
if(NOT one_line MATCHES "${EXPECTED}")
  message(FATAL_ERROR "${EXAMPLE}'s output does not match: ${EXPECTED}")
endif()
