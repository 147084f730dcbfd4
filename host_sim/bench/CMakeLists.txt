# exo_bench: register-level device models (C99) and the in-process hal/sim backend for tests.
add_library(exo_bench STATIC bench_bus.c mpu6050_model.c mprls_model.c bench_rig.c bench_backend.c)
set_target_properties(exo_bench PROPERTIES C_STANDARD 99)
target_include_directories(exo_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/firmware")
target_link_libraries(exo_bench PUBLIC exo_params m)
target_compile_options(exo_bench PRIVATE -Wall -Wextra -Werror)
