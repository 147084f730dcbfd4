# The simavr harness: the real ATmega2560 firmware ELF, cycle by cycle, on the bench models.
# Built only where libsimavr (Debian's 1.6, `pkg-config simavr`) and libelf are found.
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
  pkg_check_modules(LIBELF IMPORTED_TARGET libelf)
endif()
if(NOT SIMAVR_FOUND OR NOT LIBELF_FOUND)
  message(STATUS "host_sim/avr: libsimavr or libelf not found, AVR harness not built")
  return()
endif()

add_library(avrh STATIC avrh_err.c avrh_elf.c avrh_profile.c avrh_twi.c avrh_uart.c avrh_pwm.c
                        avrh_tifr.c avrh_machine.c
                        avrh_report.c avrh_pty.c)
target_include_directories(avrh PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(avrh PUBLIC PkgConfig::SIMAVR PkgConfig::LIBELF)
target_compile_options(avrh PRIVATE -Wall -Wextra -Werror)
set_target_properties(avrh PROPERTIES C_STANDARD 11 POSITION_INDEPENDENT_CODE ON)
set(EXO_AVR_PHASE_MAP "${CMAKE_CURRENT_SOURCE_DIR}/phases.map" CACHE INTERNAL "")

# The bridge to the bench's device models (host_sim/bench, exo_bench), once that part exists.
if(EXISTS "${PROJECT_SOURCE_DIR}/host_sim/bench/bench_bus.h")
  add_library(avrh_bench STATIC avrh_txn.c avrh_bench.c)
  target_link_libraries(avrh_bench PUBLIC avrh exo_bench)
  target_compile_options(avrh_bench PRIVATE -Wall -Wextra -Werror)
  set_target_properties(avrh_bench PROPERTIES C_STANDARD 11)

  add_executable(avr_run avr_run_main.c)
  target_link_libraries(avr_run PRIVATE avrh_bench)
  target_compile_options(avr_run PRIVATE -Wall -Wextra -Werror)
  target_compile_definitions(avr_run PRIVATE EXO_AVR_PHASE_MAP="${EXO_AVR_PHASE_MAP}")
endif()

# avr_exo: the image as a drop-in for build/native/exo on the world's lock-step socket.
if(EXISTS "${PROJECT_SOURCE_DIR}/firmware/hal/sim/lockstep_wire.h")
  add_executable(avr_exo avr_exo_main.c avrh_lockstep.c)
  target_include_directories(avr_exo PRIVATE "${PROJECT_SOURCE_DIR}/firmware")
  target_link_libraries(avr_exo PRIVATE avrh exo_params)
  target_compile_options(avr_exo PRIVATE -Wall -Wextra -Werror)
  target_compile_definitions(avr_exo PRIVATE EXO_AVR_PHASE_MAP="${EXO_AVR_PHASE_MAP}")
endif()
