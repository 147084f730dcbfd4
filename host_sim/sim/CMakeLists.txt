# exo_sim: the virtual bench (plant + bench device models), the lock-step server, the PC side
# of the serial link; build/host/hil, the host-in-the-loop runner.
# hal/sim refers to the socket backend weakly (it links without it); a weak reference does not
# pull backend_socket.o out of the archive, so every program on hal/sim (build/native/exo
# included) asks for it explicitly.
if(TARGET exo_hal_sim)
  target_link_options(exo_hal_sim INTERFACE "LINKER:--undefined=hal_sim_socket_backend")
endif()

if(TARGET exo_bench AND TARGET exo_fw AND TARGET exo_rnea)
  add_library(exo_sim STATIC world.cpp faults.cpp lockstep.cpp pc_link.cpp pty_link.cpp pairing.cpp session.cpp
                             report.cpp feedforward.cpp accel_cal_routine.cpp)
  target_include_directories(exo_sim PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/firmware")
  target_link_libraries(exo_sim PUBLIC exo_plant exo_traj exo_bench exo_fw exo_rnea)
  target_compile_options(exo_sim PRIVATE -Wall -Wextra)

  add_executable(hil hil_main.cpp)
  target_link_libraries(hil PRIVATE exo_sim)
  target_compile_options(hil PRIVATE -Wall -Wextra)
endif()
