# exo_bench: register-level device models (C99) and the in-process hal/sim backend for tests.
add_library(exo_bench STATIC bench_bus.c mpu6050_model.c mprls_model.c bench_rig.c bench_backend.c)
set_target_properties(exo_bench PROPERTIES C_STANDARD 99)
target_include_directories(exo_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/firmware")
target_link_libraries(exo_bench PUBLIC exo_params m)
target_compile_options(exo_bench PRIVATE -Wall -Wextra -Werror)

# hal/sim refers to the socket backend (firmware/hal/sim/backend_socket.c, host-in-the-loop
# issue) weakly, so the tree links without it; once the file exists every user of exo_hal_sim
# (build/native/exo among them) pulls it out of the archive with -u.
if(TARGET exo_hal_sim AND EXISTS "${PROJECT_SOURCE_DIR}/firmware/hal/sim/backend_socket.c")
  target_link_options(exo_hal_sim INTERFACE "LINKER:-u,hal_sim_socket_backend")
endif()
