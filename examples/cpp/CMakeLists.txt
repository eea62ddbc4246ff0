# The numbered examples: each its own executable, each run by a test that checks its exit status
# and a line of its output (cmake/run_example.cmake).
function(exmo_example number name expected)
  add_executable(exmo_example_${number} ${number}_${name}.cpp)
  target_link_libraries(exmo_example_${number} PRIVATE exmo::exmo)
  target_compile_options(exmo_example_${number} PRIVATE ${EXMO_WARNINGS})
  if(EXMO_BUILD_TESTS)
    add_test(NAME Example.${number}_${name}
      COMMAND ${CMAKE_COMMAND} "-DEXAMPLE=$<TARGET_FILE:exmo_example_${number}>"
        "-DARGUMENTS=${ARGN}" "-DEXPECTED=${expected}" -P "${PROJECT_SOURCE_DIR}/cmake/run_example.cmake")
  endif()
endfunction()

exmo_example(01 fk_ik "fk: tip \\(2\\.207879, 0\\.127090\\) m.*ik: cylinders 1\\.200000, 1\\.200000, 1\\.200000 m.*out of reach")
exmo_example(02 ptp2_online "periods of 10 ms.*final set points 1\\.100000, 1\\.300000, 0\\.900000 m")
exmo_example(03 time_optimal "time optimal: [0-9.]+ s, [0-9]+ set points.*ends at 1\\.100000, 1\\.500000, 0\\.900000 m")
exmo_example(04 cpc "work-space path of 1\\.200 m at 0\\.150 m/s.*halfway: tip \\([0-9.]+, -1\\.1570\\) m")
exmo_example(05 urdf_ros "exmo_excavator: boom 2\\.050 m.*points for boom_joint, arm_joint, bucket_joint"
  "${PROJECT_SOURCE_DIR}/examples/urdf/excavator.urdf")
exmo_example(06 closed_loop "periods of 10 ms; largest tracking error.*final lengths 1\\.10[0-9]+, 1\\.30[0-9]+, 0\\.90[0-9]+ m")
