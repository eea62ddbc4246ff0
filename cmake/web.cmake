# The desk that `exmo serve` serves (docs/web.md) and its browser test.
#
# The front end is TypeScript in web/src, built by Vite (from npm, pinned by
# web/package-lock.json) into build/web-dist at build time. cmake/embed.cmake then embeds the built
# index.html, app.js and app.css into the server, so `exmo serve` needs no file at run time.

# The server: Boost.Beast over Asio, header-only (docs/reliability.md says why).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_program(EXMO_NPM npm)
if(NOT EXMO_NPM OR NOT EXISTS "${EXMO_WEB_DIR}/node_modules/.bin/vite")
  message(FATAL_ERROR
    "npm or web/node_modules is missing (the desk is built by Vite from npm).\n"
    "Run `make deps` (or `cd web && npm ci`) and configure again.")
endif()

file(GLOB_RECURSE EXMO_WEB_SOURCES CONFIGURE_DEPENDS "${EXMO_WEB_DIR}/src/*")
set(EXMO_WEB_DIST "${PROJECT_BINARY_DIR}/web-dist")
set(EXMO_WEB_BUILT "${EXMO_WEB_DIST}/index.html" "${EXMO_WEB_DIST}/app.js" "${EXMO_WEB_DIST}/app.css")
add_custom_command(
  OUTPUT ${EXMO_WEB_BUILT}
  COMMAND "${EXMO_NPM}" run --silent build -- --outDir "${EXMO_WEB_DIST}" --logLevel warn
  WORKING_DIRECTORY "${EXMO_WEB_DIR}"
  DEPENDS ${EXMO_WEB_SOURCES} "${EXMO_WEB_DIR}/index.html" "${EXMO_WEB_DIR}/vite.config.mjs"
          "${EXMO_WEB_DIR}/tsconfig.json" "${EXMO_WEB_DIR}/package.json"
          "${EXMO_WEB_DIR}/package-lock.json"
  COMMENT "Type-checking and building the desk with Vite (web/)"
  VERBATIM)

set(EXMO_WEB_ASSETS_SOURCE "${PROJECT_BINARY_DIR}/generated/web_assets.cpp")
add_custom_command(
  OUTPUT "${EXMO_WEB_ASSETS_SOURCE}"
  COMMAND "${CMAKE_COMMAND}"
    "-DOUTPUT=${EXMO_WEB_ASSETS_SOURCE}"
    "-DNAMESPACE=exmo::web_assets"
    "-DASSETS=index_html=${EXMO_WEB_DIST}/index.html|app_js=${EXMO_WEB_DIST}/app.js|app_css=${EXMO_WEB_DIST}/app.css"
    -P "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
  DEPENDS ${EXMO_WEB_BUILT} "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
  COMMENT "Embedding the desk into the server"
  VERBATIM)

# Drives the desk served by the built `exmo serve` in headless Chromium (tests/web/check_desk.mjs).
# Call after the exmo_cli target exists.
function(exmo_add_web_browser_test)
  exmo_browser_test_tools("the desk's browser test" tools_found)
  if(NOT tools_found)
    return()
  endif()
  add_test(NAME WebBrowser.Desk
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/web/check_desk.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --out "${PROJECT_BINARY_DIR}/web-test"
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(WebBrowser.Desk PROPERTIES TIMEOUT 120)
  add_test(NAME WebBrowser.DeskStates
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/web/check_desk_states.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --out "${PROJECT_BINARY_DIR}/web-states-test"
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(WebBrowser.DeskStates PROPERTIES TIMEOUT 120)
  add_test(NAME WebBrowser.DeskUnits
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/web/check_desk_units.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --out "${PROJECT_BINARY_DIR}/web-units-test"
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(WebBrowser.DeskUnits PROPERTIES TIMEOUT 120)
endfunction()
