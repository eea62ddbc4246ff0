# The fuzz targets (docs/reliability.md "Fuzzing"), one file per reader, each an
# LLVMFuzzerTestOneInput. With EXMO_FUZZ (clang, `make fuzz`) each is a libFuzzer binary
# fuzz_TARGET; in the normal build each is linked with smoke_main.cpp into fuzz_smoke_TARGET,
# the ctest Fuzz.TARGET: its regression corpus fuzz/corpus/TARGET/ and a fixed-seed mutation run.
set(EXMO_FUZZ_TARGETS program_yaml machine_yaml recording_csv urdf api_json)
foreach(target ${EXMO_FUZZ_TARGETS})
  if(EXMO_FUZZ)
    set(binary fuzz_${target})
    add_executable(${binary} ${target}.cpp)
    target_link_options(${binary} PRIVATE -fsanitize=fuzzer)
  else()
    set(binary fuzz_smoke_${target})
    add_executable(${binary} ${target}.cpp smoke_main.cpp)
    add_test(NAME Fuzz.${target}
      COMMAND ${binary} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} 1000)
  endif()
  target_link_libraries(${binary} PRIVATE exmo::exmo exmo_app nlohmann_json::nlohmann_json)
  target_compile_options(${binary} PRIVATE ${EXMO_WARNINGS})
endforeach()
