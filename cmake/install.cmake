# `cmake --install`: the CLI, the library with its headers and a package config (so that
# find_package(exmo) and target_link_libraries(app exmo::exmo) work), and the presets, which
# preset_directories() looks for in share/exmo/machines.
include(CMakePackageConfigHelpers)

set(EXMO_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/exmo")
install(TARGETS exmo exmo_core exmo_methods exmo_sim exmo_io EXPORT exmoTargets INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
if(EXMO_BUILD_CLI)
  install(TARGETS exmo_cli)
endif()
install(DIRECTORY include/exmo DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY machines/ DESTINATION "${CMAKE_INSTALL_DATADIR}/exmo/machines"
        FILES_MATCHING PATTERN "*.yaml")
install(EXPORT exmoTargets NAMESPACE exmo:: DESTINATION "${EXMO_CMAKE_DIR}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/exmoConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/exmoConfig.cmake" INSTALL_DESTINATION "${EXMO_CMAKE_DIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/exmoConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/exmoConfig.cmake" "${PROJECT_BINARY_DIR}/exmoConfigVersion.cmake"
        DESTINATION "${EXMO_CMAKE_DIR}")

# Installs into a prefix inside the build tree, then configures, builds and runs
# examples/consumer against it, as a project that uses exmo would.
function(exmo_add_consumer_test)
  # A sanitized exmo needs its users built with the sanitizers too.
  set(consumer_flags "")
  if(EXMO_SANITIZE)
    set(consumer_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
  endif()
  add_test(NAME Install.ConsumerBuildsAgainstTheInstalledTree
    COMMAND "${CMAKE_COMMAND}"
      "-DEXMO_BUILD_DIR=${PROJECT_BINARY_DIR}"
      "-DPREFIX=${PROJECT_BINARY_DIR}/install-test"
      "-DCONSUMER_SOURCE=${PROJECT_SOURCE_DIR}/examples/consumer"
      "-DCONSUMER_BUILD=${PROJECT_BINARY_DIR}/consumer-test"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DCONSUMER_FLAGS=${consumer_flags}"
      -P "${PROJECT_SOURCE_DIR}/cmake/consumer_test.cmake")
  set_tests_properties(Install.ConsumerBuildsAgainstTheInstalledTree PROPERTIES TIMEOUT 120)
endfunction()
