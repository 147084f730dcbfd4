# exo_plant: finger rigid-body dynamics on Eq. 10's contact mapping (the twin's statics), and
# the pneumatics.
add_library(exo_plant STATIC plant.cpp finger_dynamics.cpp pneumatics.cpp)
target_include_directories(exo_plant PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(exo_plant PUBLIC exo_common exo_model Eigen3::Eigen)
target_compile_options(exo_plant PRIVATE -Wall -Wextra)
