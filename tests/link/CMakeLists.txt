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

# The link's own sources (not exo_fw: that holds the real app and hal) over the fakes.
file(GLOB link_sources CONFIGURE_DEPENDS "${LINK_SRC_DIR}/*.c")
list(FILTER link_sources EXCLUDE REGEX "ref_sink\\.c$")  # the fakes stand in for the buffer
set(link_fake_sources "${CMAKE_CURRENT_SOURCE_DIR}/fakes/fake.c")
if(EXISTS "${PROJECT_SOURCE_DIR}/firmware/core/settings.c")
  list(APPEND link_fake_sources "${PROJECT_SOURCE_DIR}/firmware/core/settings.c")
else()
  list(APPEND link_fake_sources "${CMAKE_CURRENT_SOURCE_DIR}/fakes/fake_settings.c")
endif()
add_library(exo_link_faked STATIC ${link_sources} ${link_fake_sources})
target_include_directories(exo_link_faked PUBLIC "${PROJECT_SOURCE_DIR}/firmware" "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(exo_link_faked PUBLIC exo_params m)
target_compile_options(exo_link_faked PRIVATE ${EXO_FW_WARNINGS})

file(GLOB link_unit_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(link_unit_tests ${link_unit_tests})
target_link_libraries(link_unit_tests PRIVATE exo_link_faked GTest::gtest_main)
set_target_properties(link_unit_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
gtest_discover_tests(link_unit_tests)

# The link on a pseudo-terminal over the fakes, for pc_bridge's tests (tests/pc_bridge/).
add_executable(link_pty_device pty_device.c pty_open.c)
target_link_libraries(link_pty_device PRIVATE exo_link_faked)
set_target_properties(link_pty_device PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")

# The paper trajectory as a reference file, for the end-to-end stream test.
if(TARGET exo_traj)
  add_executable(link_paper_ref paper_ref.cpp)
  target_link_libraries(link_paper_ref PRIVATE exo_traj)
  set_target_properties(link_paper_ref PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
endif()

# The native firmware on the bench rig behind a pty, for the end-to-end tests (tests/link/).
if(EXISTS "${PROJECT_SOURCE_DIR}/firmware/core/app.c" AND TARGET exo_bench AND TARGET exo_hal_sim)
  add_executable(link_bench_pty bench_pty.c pty_open.c)
  target_link_libraries(link_bench_pty PRIVATE exo_fw exo_hal_sim exo_bench exo_fw m)
  target_compile_options(link_bench_pty PRIVATE -Wall -Wextra)
  set_target_properties(link_bench_pty PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
endif()
