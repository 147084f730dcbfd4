# exo_rnea: inverse dynamics of serial chains (issue 5). The MPI part is built when MPI is
# found (mpich); the CLIs build/host/rnea and build/host/refgen link it then.
option(EXO_RNEA_NATIVE "compile the RNEA kernels for this CPU (-march=native)" ON)
find_package(tinyxml2 QUIET CONFIG)
if(NOT TARGET tinyxml2::tinyxml2)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
  add_library(tinyxml2::tinyxml2 ALIAS PkgConfig::TINYXML2)
endif()

add_library(exo_rnea STATIC
  model.cpp serial.cpp batch.cpp scan.cpp urdf.cpp soft_digit.cpp knots_csv.cpp serial_soa.cpp)
target_include_directories(exo_rnea PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(exo_rnea PUBLIC Eigen3::Eigen Threads::Threads exo_common
                      PRIVATE tinyxml2::tinyxml2)
target_compile_options(exo_rnea PRIVATE -Wall -Wextra -O3)
if(EXO_RNEA_NATIVE)
  # Eigen objects cross this library's boundary into code built without -march=native: with
  # AVX-512 Eigen would allocate 64-byte aligned (its own malloc wrapper) and the other side
  # would free with plain free(). Eigen is not where the time goes (the kernels are), so it
  # is kept unvectorised here, which makes it use malloc/free like the rest.
  target_compile_options(exo_rnea PRIVATE -march=native -mprefer-vector-width=512)
  target_compile_definitions(exo_rnea PRIVATE EIGEN_DONT_VECTORIZE)
endif()

find_package(MPI QUIET COMPONENTS CXX)
set(EXO_RNEA_CLI_LIBS exo_rnea)
if(MPI_CXX_FOUND)
  add_library(exo_rnea_mpi STATIC mpi.cpp)
  target_link_libraries(exo_rnea_mpi PUBLIC exo_rnea MPI::MPI_CXX)
  target_compile_definitions(exo_rnea_mpi PUBLIC EXO_RNEA_HAVE_MPI=1)
  target_compile_options(exo_rnea_mpi PRIVATE -Wall -Wextra)
  set(EXO_RNEA_CLI_LIBS exo_rnea_mpi)
endif()

add_executable(rnea rnea_main.cpp cli_args.cpp)
target_link_libraries(rnea PRIVATE ${EXO_RNEA_CLI_LIBS})
target_compile_options(rnea PRIVATE -Wall -Wextra)

# Timing driver of `make bench` (mk/rnea.mk, tools/rnea/bench.py).
add_executable(rnea_bench bench_main.cpp)
target_link_libraries(rnea_bench PRIVATE exo_rnea)
target_compile_options(rnea_bench PRIVATE -Wall -Wextra)
set_target_properties(rnea_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${EXO_BUILD_ROOT}/bench")

# Reference generator: trajectory (host_sim/traj) -> reference file with tau_ff.
add_executable(refgen refgen_main.cpp cli_args.cpp)
target_link_libraries(refgen PRIVATE exo_rnea exo_traj)
target_compile_options(refgen PRIVATE -Wall -Wextra)
