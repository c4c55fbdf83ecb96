cmake_minimum_required(VERSION 3.25)
project(sqhoi VERSION 0.1.0 LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# SQHOI_DESKTOP: build the desktop side (float reference, codegen, tools and
# the tests that need them). Off for cross builds, which take kernels/ and
# runtime/ plus the freestanding test suites (see tests/CMakeLists.txt).
# Bare metal (CMAKE_SYSTEM_NAME Generic) cannot build the desktop side.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(SQHOI_DESKTOP_DEFAULT OFF)
else()
  set(SQHOI_DESKTOP_DEFAULT ON)
endif()
option(SQHOI_DESKTOP "Build desktop tools, codegen and desktop-only tests" ${SQHOI_DESKTOP_DEFAULT})
# Tests default on for a top-level build with an OS to run them (not for a
# firmware project that adds sqhoi with add_subdirectory, nor bare metal).
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(SQHOI_TESTS_DEFAULT ON)
else()
  set(SQHOI_TESTS_DEFAULT OFF)
endif()
option(SQHOI_TESTS "Build the test suites" ${SQHOI_TESTS_DEFAULT})
option(SQHOI_FIRMWARE "Build the bare-metal firmware example (cross/firmware)" OFF)
option(SQHOI_FUZZ "Build the libFuzzer harnesses (tests/fuzz; clang: cmake --preset fuzz)" OFF)
option(SQHOI_INSTALL "Generate install rules and the sqhoi CMake package" ${PROJECT_IS_TOP_LEVEL})

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(sqhoi_flags)

add_subdirectory(kernels)
add_subdirectory(runtime)

if(SQHOI_DESKTOP)
  add_subdirectory(codegen)
  add_subdirectory(models)
  add_subdirectory(tools)
elseif(SQHOI_CODEGEN_EXECUTABLE)
  # Cross builds: a host-built sqhoi-codegen generates the model packages,
  # which then compile for the target (the cross presets point at build/release).
  if(EXISTS ${SQHOI_CODEGEN_EXECUTABLE})
    add_subdirectory(models)
  else()
    message(STATUS "sqhoi: no host sqhoi-codegen at ${SQHOI_CODEGEN_EXECUTABLE} (build the release preset "
                   "first); model packages and their tests are not built")
  endif()
endif()

if(SQHOI_TESTS OR SQHOI_FIRMWARE)
  enable_testing()
endif()
if(SQHOI_TESTS)
  include(sqhoi_testing)
  add_subdirectory(tests)
endif()

# sqhoi-bench (tools/bench/sqhoi_bench): desktop and aarch64 alike (not bare metal), wherever packages are built.
if((TARGET sqhoi_model_edge OR TARGET sqhoi_model_paper) AND NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(tools/bench/sqhoi_bench)
endif()

# The firmware pipeline is portable code: its host test (checksum golden) is
# part of the host and aarch64 suites; the ELF itself only for arm-none-eabi.
add_subdirectory(cross/firmware)

if(SQHOI_INSTALL)
  include(sqhoi_install)
endif()
