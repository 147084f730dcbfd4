# Harness tests: a small AVR program of our own (fw/harness_fw.c, built with avr-gcc) runs in
# the harness against a fake I2C target. Needs the harness (libsimavr) and avr-gcc.
find_program(EXO_AVR_GCC avr-gcc)
if(NOT TARGET avrh OR NOT EXO_AVR_GCC)
  message(STATUS "tests/avr: harness or avr-gcc missing, AVR harness tests not built")
  return()
endif()

set(HARNESS_FW_ELF "${EXO_BUILD_ROOT}/tests/avr/harness_fw.elf")
add_custom_command(
  OUTPUT "${HARNESS_FW_ELF}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${EXO_BUILD_ROOT}/tests/avr"
  COMMAND "${EXO_AVR_GCC}" -mmcu=atmega2560 -DF_CPU=16000000UL -Os -std=gnu11
          -Wall -Wextra -Werror -o "${HARNESS_FW_ELF}"
          "${CMAKE_CURRENT_SOURCE_DIR}/fw/harness_fw.c" -lm
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fw/harness_fw.c"
  COMMENT "avr-gcc: harness test program")
add_custom_target(avr_harness_fw ALL DEPENDS "${HARNESS_FW_ELF}")

# A GoogleTest binary that runs the harness test program.
function(avr_harness_test name source lib)
  add_executable(${name} ${source})
  add_dependencies(${name} avr_harness_fw)
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HARNESS_FW_ELF="${HARNESS_FW_ELF}"
    HARNESS_FW_MAP="${CMAKE_CURRENT_SOURCE_DIR}/fw/harness_fw.map")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
  gtest_discover_tests(${name})
endfunction()

avr_harness_test(avr_harness_tests harness_test.cpp avrh)
if(TARGET avrh_bench)
  avr_harness_test(avr_bench_bridge_tests bench_bridge_test.cpp avrh_bench)
endif()

add_executable(avr_tifr_tests tifr_test.cpp)
target_link_libraries(avr_tifr_tests PRIVATE avrh GTest::gtest_main)
set_target_properties(avr_tifr_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/tests")
gtest_discover_tests(avr_tifr_tests)
