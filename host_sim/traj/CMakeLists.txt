# exo_traj: reference trajectories (paper polynomials, CSV) -> q_d, qd_d, qdd_d.
add_library(exo_traj STATIC trajectory.cpp curves.cpp finger_pose.cpp)
target_include_directories(exo_traj PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(exo_traj PUBLIC exo_common Eigen3::Eigen)
target_compile_options(exo_traj PRIVATE -Wall -Wextra)
