# The serial link's C tests.
#  - tests/firmware/link/*_test.cpp (CRC, frames, payloads against tests/vectors/) belong to the
#    firmware test binary, whose tests/firmware/CMakeLists.txt globs them; until that file
#    exists they are built here.
#  - link_unit_tests: the console, settings table and EEPROM image, built from the link's
#    sources against the fakes in this folder (fake_*.c), so it runs without app/hal.
set(LINK_SRC_DIR "${PROJECT_SOURCE_DIR}/firmware/link")

if(NOT EXISTS "${PROJECT_SOURCE_DIR}/tests/firmware/CMakeLists.txt")
  file(GLOB link_fw_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/firmware/link/*_test.cpp")
  add_executable(link_codec_tests ${link_fw_tests}
    "${LINK_SRC_DIR}/crc16.c" "${LINK_SRC_DIR}/frame.c" "${LINK_SRC_DIR}/messages.c")
  target_include_directories(link_codec_tests PRIVATE "${PROJECT_SOURCE_DIR}/firmware")
  target_link_libraries(link_codec_tests PRIVATE exo_params GTest::gtest_main m)
  set_target_properties(link_codec_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
  gtest_discover_tests(link_codec_tests)
endif()
