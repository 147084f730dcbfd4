# exo_model: the double-precision twin of the firmware's model and laws (Eigen).
add_library(exo_model STATIC exo_model.cpp)
target_include_directories(exo_model PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(exo_model PUBLIC exo_common Eigen3::Eigen)
target_compile_options(exo_model PRIVATE -Wall -Wextra -Werror)

# control_maps: CSV of det L_G h and the law's pressures over the configuration space and
# along the paper's Section 5.3 trajectory (plotted by tools/control/plot_maps.py).
add_executable(control_maps control_maps.cpp)
target_link_libraries(control_maps PRIVATE exo_model)
target_compile_options(control_maps PRIVATE -Wall -Wextra -Werror)
