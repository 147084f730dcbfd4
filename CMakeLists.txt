# Native build: the firmware against hal/sim, the host simulator, the RNEA engine, the tests.
# The AVR image is built by the Makefile (mk/avr.mk), not here.
cmake_minimum_required(VERSION 3.19)
project(exo_digit C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(EXO_BUILD_ROOT "${PROJECT_SOURCE_DIR}/build" CACHE PATH "where native, host and bench outputs go")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/host")
set(EXO_FW_WARNINGS -Wall -Wextra -Werror)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()

# ---- parameters: params/exo_digit.toml -> gen/exo_params.h (never edited by hand) ----------
set(EXO_GEN_DIR "${CMAKE_BINARY_DIR}/gen")
add_custom_command(
  OUTPUT "${EXO_GEN_DIR}/exo_params.h"
  COMMAND python3 "${PROJECT_SOURCE_DIR}/tools/gen_params.py"
          "${PROJECT_SOURCE_DIR}/params/exo_digit.toml" "${EXO_GEN_DIR}/exo_params.h"
  DEPENDS "${PROJECT_SOURCE_DIR}/params/exo_digit.toml" "${PROJECT_SOURCE_DIR}/tools/gen_params.py"
  COMMENT "Generating exo_params.h from params/exo_digit.toml")
add_custom_target(exo_params_gen DEPENDS "${EXO_GEN_DIR}/exo_params.h")
add_library(exo_params INTERFACE)
target_include_directories(exo_params INTERFACE "${EXO_GEN_DIR}")
add_dependencies(exo_params exo_params_gen)

# ---- firmware, native: the portable core + drivers, and hal/sim (chosen at link time) -------
file(GLOB EXO_FW_SOURCES CONFIGURE_DEPENDS
  firmware/core/*.c firmware/drivers/*.c firmware/control/*.c firmware/link/*.c)
if(EXO_FW_SOURCES)
  add_library(exo_fw STATIC ${EXO_FW_SOURCES})
  target_include_directories(exo_fw PUBLIC firmware)
  target_link_libraries(exo_fw PUBLIC exo_params m)
  target_compile_options(exo_fw PRIVATE ${EXO_FW_WARNINGS})
endif()

file(GLOB EXO_HAL_SIM_SOURCES CONFIGURE_DEPENDS firmware/hal/sim/*.c)
if(EXO_HAL_SIM_SOURCES)
  add_library(exo_hal_sim STATIC ${EXO_HAL_SIM_SOURCES})
  target_include_directories(exo_hal_sim PUBLIC firmware)
  target_link_libraries(exo_hal_sim PUBLIC exo_params)
  target_compile_options(exo_hal_sim PRIVATE ${EXO_FW_WARNINGS})
endif()

if(EXISTS "${PROJECT_SOURCE_DIR}/firmware/main.c" AND TARGET exo_fw AND TARGET exo_hal_sim)
  add_executable(exo firmware/main.c)
  target_compile_options(exo PRIVATE ${EXO_FW_WARNINGS})
  target_link_libraries(exo PRIVATE exo_fw exo_hal_sim exo_fw)
  set_target_properties(exo PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/native")
endif()

# ---- host side: each host_sim/<part>/ and tests/<part>/ brings its own CMakeLists.txt ------
file(GLOB EXO_HOST_PARTS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/host_sim/*/CMakeLists.txt")
foreach(part ${EXO_HOST_PARTS})
  get_filename_component(dir "${part}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()

file(GLOB EXO_TEST_PARTS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/*/CMakeLists.txt")
foreach(part ${EXO_TEST_PARTS})
  get_filename_component(dir "${part}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()
