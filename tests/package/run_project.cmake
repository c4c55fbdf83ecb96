# ctest driver for the package tests: optionally installs a sqhoi build, then
# configures and builds a small CMake project against it, and checks the
# expected outcome. EXPECT:
#   pass             configure and build succeed (then `ctest` in it if RUN_TESTS)
#   configure_error  configure fails and its output matches REGEX
#   build_error      configure succeeds, the build fails and its output matches REGEX
# cmake [-DINSTALL_FROM=<sqhoi build> -DPREFIX=<dir>] -DSOURCE=<project> -DBUILD=<dir>
#       [-DARGS=<a|b|..>] -DEXPECT=.. [-DREGEX=..] [-DRUN_TESTS=ON] -P run_project.cmake
cmake_minimum_required(VERSION 3.25)
if(INSTALL_FROM)
  file(REMOVE_RECURSE ${PREFIX})
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${INSTALL_FROM} --prefix ${PREFIX}
    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install ${INSTALL_FROM} --prefix ${PREFIX} failed: ${err}")
  endif()
endif()
file(REMOVE_RECURSE ${BUILD})
string(REPLACE "|" ";" args "${ARGS}")
# One step (configure or build) of the project; with EXPECT <step>_error it
# must fail with output matching REGEX, and the script ends there.
macro(run_step step doing)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  set(text "${out}${err}")
  message("${text}")
  if(EXPECT STREQUAL "${step}_error")
    if(rc EQUAL 0)
      message(FATAL_ERROR "${doing} ${SOURCE} succeeded; expected it to fail matching '${REGEX}'")
    endif()
    if(NOT text MATCHES "${REGEX}")
      message(FATAL_ERROR "${doing} ${SOURCE} failed, but without the expected message '${REGEX}'")
    endif()
    message(STATUS "${step} failed as expected")
    return()
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${doing} ${SOURCE} failed (exit ${rc})")
  endif()
endmacro()
run_step(configure configuring ${CMAKE_COMMAND} -S ${SOURCE} -B ${BUILD} -G Ninja ${args})
run_step(build building ${CMAKE_COMMAND} --build ${BUILD} -j 2)
if(RUN_TESTS)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ctest --test-dir ${BUILD} --output-on-failure -V RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the tests of ${SOURCE} failed (exit ${rc})")
  endif()
endif()
message(STATUS "${SOURCE} configured and built")
