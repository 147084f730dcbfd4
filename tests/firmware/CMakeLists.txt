# One GoogleTest binary from every tests/firmware/**/*_test.cpp (other parts drop theirs here),
# linking the portable firmware, hal/sim and the bench device models.
file(GLOB_RECURSE EXO_FW_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
if(EXO_FW_TESTS)
  add_executable(firmware_tests ${EXO_FW_TESTS})
  target_include_directories(firmware_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(firmware_tests PRIVATE exo_fw exo_hal_sim exo_bench exo_fw GTest::gtest_main)
  target_compile_definitions(firmware_tests PRIVATE EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(firmware_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
  gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 30)
endif()
