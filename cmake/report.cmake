# The HTML report's assets and its browser test (docs/report.md).
#
# report.html is one self-contained page: the uPlot plotting library (from npm, pinned by
# web/package-lock.json), its stylesheet and the report's own script and style (web/report/) are
# embedded into the exmo library at build time by cmake/embed.cmake, so a report opens offline.

set(EXMO_WEB_DIR "${PROJECT_SOURCE_DIR}/web")
set(EXMO_UPLOT_DIR "${EXMO_WEB_DIR}/node_modules/uplot/dist")
if(NOT EXISTS "${EXMO_UPLOT_DIR}/uPlot.iife.min.js")
  message(FATAL_ERROR
    "web/node_modules is missing (the report embeds the uPlot plotting library from npm).\n"
    "Run `make deps` (or `cd web && npm ci`) and configure again.")
endif()

set(EXMO_REPORT_ASSET_FILES
  "${EXMO_UPLOT_DIR}/uPlot.iife.min.js"
  "${EXMO_UPLOT_DIR}/uPlot.min.css"
  "${EXMO_WEB_DIR}/report/report.js"
  "${EXMO_WEB_DIR}/report/report.css")
set(EXMO_REPORT_ASSETS_SOURCE "${PROJECT_BINARY_DIR}/generated/report_assets.cpp")
add_custom_command(
  OUTPUT "${EXMO_REPORT_ASSETS_SOURCE}"
  COMMAND "${CMAKE_COMMAND}"
    "-DOUTPUT=${EXMO_REPORT_ASSETS_SOURCE}"
    "-DNAMESPACE=exmo::report_assets"
    "-DASSETS=uplot_js=${EXMO_UPLOT_DIR}/uPlot.iife.min.js|uplot_css=${EXMO_UPLOT_DIR}/uPlot.min.css|report_js=${EXMO_WEB_DIR}/report/report.js|report_css=${EXMO_WEB_DIR}/report/report.css"
    -P "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
  DEPENDS ${EXMO_REPORT_ASSET_FILES} "${PROJECT_SOURCE_DIR}/cmake/embed.cmake"
          "${EXMO_WEB_DIR}/package-lock.json"
  COMMENT "Embedding uPlot and web/report/report.js into the report writer"
  VERBATIM)

# Finds what every browser test runs on: node, Debian's Chromium and playwright-core from npm
# (EXMO_NODE, EXMO_CHROMIUM). Sets `found` in the caller; when something is missing, warns that
# `test` is not registered.
function(exmo_browser_test_tools test found)
  find_program(EXMO_NODE node)
  find_program(EXMO_CHROMIUM NAMES chromium chromium-browser)
  if(NOT EXMO_NODE OR NOT EXMO_CHROMIUM OR NOT EXISTS "${EXMO_WEB_DIR}/node_modules/playwright-core")
    message(WARNING "node, chromium or playwright-core is missing: ${test} is not registered "
                    "(run `make deps`)")
    set(${found} FALSE PARENT_SCOPE)
  else()
    set(${found} TRUE PARENT_SCOPE)
  endif()
endfunction()

# Opens a report planned by the built CLI in headless Chromium (Debian's package) and checks that
# every chart was drawn and that the page logged no error. Call after the exmo_cli target exists.
function(exmo_add_report_browser_test)
  exmo_browser_test_tools("the report's browser test" tools_found)
  if(NOT tools_found)
    return()
  endif()
  add_test(NAME ReportBrowser.DrawsEveryChart
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/ptp2-fig4.yaml"
      --out "${PROJECT_BINARY_DIR}/report-test"
      --nodes 6
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.DrawsEveryChart PROPERTIES TIMEOUT 180)
  add_test(NAME ReportBrowser.DrawsFig6OfASimulation
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --command simulate
      --program "${PROJECT_SOURCE_DIR}/examples/ptp2-fig4.yaml"
      --out "${PROJECT_BINARY_DIR}/report-simulate-test"
      --nodes 6
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.DrawsFig6OfASimulation PROPERTIES TIMEOUT 180)
  # A run the controller stops: the header says so first and Fig. 6 greys the time after it.
  add_test(NAME ReportBrowser.SaysAStoppedRunFirst
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --command simulate
      --program "${PROJECT_SOURCE_DIR}/examples/ptp2-fig4.yaml"
      --fault "{kind: sensor_freeze, drive: arm, at: 0.5 s}"
      --out "${PROJECT_BINARY_DIR}/report-stopped-test"
      --nodes 6
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.SaysAStoppedRunFirst PROPERTIES TIMEOUT 180)
  add_test(NAME ReportBrowser.DrawsAJointMachine
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/urdf/ptp2-joints.yaml"
      --out "${PROJECT_BINARY_DIR}/report-joints-test"
      --joints true --machine exmo_excavator --nodes 3
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.DrawsAJointMachine PROPERTIES TIMEOUT 180)
  # Fig. 1: the nodes, the polyline through them and the programmed velocities at them, and the
  # stretches the limits slowed (its corners).
  add_test(NAME ReportBrowser.MarksPtp1NodesAndVelocities
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/ptp1-fig1.yaml"
      --out "${PROJECT_BINARY_DIR}/report-ptp1-test"
      --method ptp1 --nodes 8 --arrows 8 --stretches slowed
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.MarksPtp1NodesAndVelocities PROPERTIES TIMEOUT 180)
  # Fig. 7: eq. (7)'s stretch and the closing supplement marked, the cutting-angle axis on the cut.
  # A grade: the design profile (15 points, one run) and the existing ground over the fixture.
  add_test(NAME ReportBrowser.DrawsAGradesDesign
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/site/grade.yaml"
      --out "${PROJECT_BINARY_DIR}/report-grade-test"
      --method grade --design 15
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.DrawsAGradesDesign PROPERTIES TIMEOUT 180)
  add_test(NAME ReportBrowser.MarksTheCpcStretches
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/cpc-fig7.yaml"
      --out "${PROJECT_BINARY_DIR}/report-cpc-test"
      --method cpc --stretches eq7,supplement --cut 17,65
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.MarksTheCpcStretches PROPERTIES TIMEOUT 180)
  # docs/fences.md: a ceiling, a wall and a zone drawn hatched, each one's closest approach ringed.
  add_test(NAME ReportBrowser.DrawsTheFences
    COMMAND "${EXMO_NODE}" "${PROJECT_SOURCE_DIR}/tests/report/check_report.mjs"
      --exmo "$<TARGET_FILE:exmo_cli>"
      --program "${PROJECT_SOURCE_DIR}/examples/ptp2-fences.yaml"
      --out "${PROJECT_BINARY_DIR}/report-fences-test"
      --nodes 6 --fences 3
      --chromium "${EXMO_CHROMIUM}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ReportBrowser.DrawsTheFences PROPERTIES TIMEOUT 180)
endfunction()
