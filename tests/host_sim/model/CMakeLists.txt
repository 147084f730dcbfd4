# The model twin's tests, and the float32 firmware against the twin.
file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(model_tests ${tests})
target_link_libraries(model_tests PRIVATE exo_model exo_common GTest::gtest_main)
if(TARGET exo_fw)
  target_link_libraries(model_tests PRIVATE exo_fw)
endif()
set_target_properties(model_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
gtest_discover_tests(model_tests)
