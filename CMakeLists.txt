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
# SQHOI_MODELS: build sqhoi's own model packages (models/) and the desktop tools
# that link them (tools/). Off (the default as a subproject): the libraries and,
# on a desktop host, sqhoi-codegen and sqhoi-synth only (the host tools a
# firmware project needs).
option(SQHOI_MODELS "Build sqhoi's model packages and the tools that link them" ${PROJECT_IS_TOP_LEVEL})
if(SQHOI_TESTS AND NOT SQHOI_MODELS)
  message(FATAL_ERROR "sqhoi: SQHOI_MODELS=OFF needs SQHOI_TESTS=OFF (the tests use the model packages)")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(sqhoi_flags)
# sqhoi_add_model() and sqhoi_add_trained_model(), also for a project that adds
# sqhoi with add_subdirectory (installed with the package for find_package).
include(sqhoi_add_model)
# The trained, shipped edge checkpoint, for sqhoi_add_trained_model in a project
# that adds sqhoi with add_subdirectory (the installed sqhoiTools package sets it too).
set(SQHOI_TRAINED_EDGE_DIR ${PROJECT_SOURCE_DIR}/models/trained/edge CACHE PATH
    "The trained edge checkpoint directory (model.safetensors, config.json)")

add_subdirectory(kernels)
add_subdirectory(runtime)

# This build defines the host tools (sqhoi-codegen, sqhoi-synth) that
# sqhoi_add_model runs; models/ may use them before tools/ defines sqhoi-synth.
set(SQHOI_BUILDS_HOST_TOOLS ${SQHOI_DESKTOP})
if(SQHOI_DESKTOP)
  add_subdirectory(codegen)
  if(SQHOI_MODELS)
    add_subdirectory(models)
    add_subdirectory(tools)
  else()
    add_subdirectory(tools/synth)
  endif()
elseif(SQHOI_CODEGEN_EXECUTABLE AND SQHOI_MODELS)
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
# armcount (tools/bench/armcount): exact instruction counts under qemu-aarch64, for aarch64 Linux builds.
if(TARGET sqhoi_bench_core AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  add_subdirectory(tools/bench/armcount)
endif()

# The firmware pipeline is portable code: its host test (checksum golden) is
# part of the host and aarch64 suites; the ELF itself only for arm-none-eabi.
add_subdirectory(cross/firmware)

if(SQHOI_INSTALL)
  include(sqhoi_install)
endif()
