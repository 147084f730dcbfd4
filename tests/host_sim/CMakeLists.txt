# One GoogleTest binary per folder of tests/host_sim/: a part adds tests/host_sim/<part>/ with
# *_test.cpp files and, when it needs more than exo_common, a CMakeLists.txt of its own.
file(GLOB EXO_HOST_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${EXO_HOST_TEST_DIRS})
  if(IS_DIRECTORY "${dir}")
    if(EXISTS "${dir}/CMakeLists.txt")
      add_subdirectory("${dir}")
    endif()
  endif()
endforeach()
