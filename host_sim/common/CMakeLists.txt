add_library(exo_common STATIC params.cpp)
target_include_directories(exo_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(exo_common PRIVATE EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(exo_common PRIVATE -Wall -Wextra)
