# Every tests/<suite>/CMakeLists.txt is a suite; adding a folder adds it.
# Freestanding suites test kernels/ and runtime/ only and also build when
# SQHOI_DESKTOP is OFF (cross builds, run under qemu-user); every other suite
# needs the desktop side and is built only with SQHOI_DESKTOP. `package` holds
# CMake-level tests of the installed package (no target code).
set(SQHOI_FREESTANDING_SUITES kernels geometry runtime streaming firmware cross package)

file(GLOB SQHOI_TEST_SUITES LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SQHOI_TEST_SUITES})
  get_filename_component(suite ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    if(SQHOI_DESKTOP OR suite IN_LIST SQHOI_FREESTANDING_SUITES)
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()
