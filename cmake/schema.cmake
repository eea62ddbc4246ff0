# The JSON Schemas of the program and machine files (schema/, docs/formats.md): embedded into the
# server, which answers them at GET /api/schema/program and /api/schema/machine, and their test.

set(EXMO_SCHEMA_FILES
  "${PROJECT_SOURCE_DIR}/schema/program.schema.json"
  "${PROJECT_SOURCE_DIR}/schema/machine.schema.json")
set(EXMO_SCHEMA_ASSETS_SOURCE "${PROJECT_BINARY_DIR}/generated/schema_assets.cpp")
add_custom_command(
  OUTPUT "${EXMO_SCHEMA_ASSETS_SOURCE}"
  COMMAND "${CMAKE_COMMAND}"
    "-DOUTPUT=${EXMO_SCHEMA_ASSETS_SOURCE}"
    "-DNAMESPACE=exmo::schema_assets"
    "-DASSETS=program_schema=${PROJECT_SOURCE_DIR}/schema/program.schema.json|machine_schema=${PROJECT_SOURCE_DIR}/schema/machine.schema.json"
    -P "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
  DEPENDS ${EXMO_SCHEMA_FILES} "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
  COMMENT "Embedding the program and machine schemas into the server"
  VERBATIM)

# Validates every example against the schemas with Ajv (from npm, web/package-lock.json), and
# checks that broken files are refused at their key (tests/schema/check_schemas.mjs); and drives
# the desk's schema check in Chromium. Call after the exmo_cli target exists.
# tests/test_schema.cpp checks that the schemas and the C++ readers know the same keys.
function(exmo_add_schema_test)
  find_program(EXMO_NODE node)
  if(NOT EXMO_NODE OR NOT EXISTS "${EXMO_WEB_DIR}/node_modules/ajv")
    message(WARNING "node or ajv is missing: Schema.ValidatesTheExamples is not registered "
                    "(run `make deps`)")
    return()
  endif()
  add_test(NAME Schema.ValidatesTheExamples
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/schema/check_schemas.mjs"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  # The desk's use of the program schema, in Chromium (tests/schema/check_desk_schema.mjs).
  exmo_browser_test_tools("the desk's schema test" tools_found)
  if(NOT tools_found)
    return()
  endif()
  add_test(NAME WebBrowser.DeskChecksTheSchema
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/schema/check_desk_schema.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --out "${PROJECT_BINARY_DIR}/desk-schema-test"
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(WebBrowser.DeskChecksTheSchema PROPERTIES TIMEOUT 120)
endfunction()
