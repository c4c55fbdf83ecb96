# A firmware project that uses sqhoi the way a user does (docs/cross.md): the
# installed package for its target (find_package), the host tools package for
# the build host (sqhoi-codegen, sqhoi-synth), the trained edge model packaged
# for this target, and one program that streams the committed test clip through
# it. One CMakeLists for every target: Linux (x86_64, aarch64 under the
# toolchain's emulator) and the Cortex-M55 on the MPS3 AN547 (bare metal,
# qemu-system-arm). ctest runs it and checks the committed golden checksum.
#   installed sqhoi: -Dsqhoi_DIR=<target prefix>/lib/cmake/sqhoi (or CMAKE_PREFIX_PATH)
#                    and, cross-compiling, -DsqhoiTools_DIR=<host prefix>/lib/cmake/sqhoiTools
#   source tree:     -DSQHOI_SOURCE_DIR=<sqhoi checkout> (add_subdirectory; cross-compiling
#                    also -DSQHOI_CODEGEN_EXECUTABLE=... -DSQHOI_SYNTH_EXECUTABLE=... of a host build)
cmake_minimum_required(VERSION 3.25)
project(sqhoi_consumer LANGUAGES C CXX ASM)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(SQHOI_SOURCE_DIR)
  set(SQHOI_DESKTOP OFF CACHE BOOL "" FORCE)   # kernels + runtime only
  set(SQHOI_TESTS OFF CACHE BOOL "" FORCE)     # already the default as a subproject
  add_subdirectory(${SQHOI_SOURCE_DIR} sqhoi EXCLUDE_FROM_ALL)
else()
  find_package(sqhoi 0.1 REQUIRED CONFIG)
endif()
if(NOT SQHOI_TRAINED_EDGE_DIR)
  message(FATAL_ERROR "sqhoi consumer: SQHOI_TRAINED_EDGE_DIR (the trained edge checkpoint) is not set: "
                      "find the host tools package (sqhoiTools) or pass -DSQHOI_TRAINED_EDGE_DIR=<dir>")
endif()

# The trained edge model with the 16x8 backbone, generated for this target at
# build time (the same package as sqhoi's own edge_trained_16x8). The budget
# this firmware plans for (128 KiB of its 512 KiB DTCM for the arena, 3 MiB of
# flash for weights and plan) fails the build, with the numbers, if exceeded.
# On the Cortex-M55 the package is a cortex-m55 one: Helium kernels, and arena
# scratch for Helium and the reference only (a portable package plans every ISA's).
set(model_target)
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "cortex-m55")
  set(model_target CODEGEN_TARGET cortex-m55)
endif()
sqhoi_add_trained_model(TARGET edge_model NAME edge_trained_16x8 CHECKPOINT_DIR ${SQHOI_TRAINED_EDGE_DIR}
  INT16_BACKBONE ${model_target} MAX_ARENA_BYTES 131072 MAX_FLASH_BYTES 3145728)

# The committed golden: the checksum of this program's outputs, equal on every target.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/golden.txt golden REGEX "^0x[0-9a-f]+$")
set(board_dir ${CMAKE_CURRENT_SOURCE_DIR}/../board)
set(clip_dir ${CMAKE_CURRENT_SOURCE_DIR}/clip)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(board_source ${board_dir}/mps3_an547.c)
else()
  set(board_source ${board_dir}/hosted.c)
endif()
add_executable(sqhoi_consumer main.cpp clip.S ${board_source})
set_source_files_properties(clip.S PROPERTIES COMPILE_OPTIONS "-Wa,-I${clip_dir}" OBJECT_DEPENDS ${clip_dir}/clip.rgb)
target_include_directories(sqhoi_consumer PRIVATE ${board_dir} ${clip_dir})
target_link_libraries(sqhoi_consumer PRIVATE edge_model sqhoi::runtime sqhoi::kernels)
target_compile_definitions(sqhoi_consumer PRIVATE SQHOI_CONSUMER_GOLDEN=${golden}u)
target_compile_options(sqhoi_consumer PRIVATE -Wall -Wextra $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)

enable_testing()
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # MPS3 AN547: weights and the clip in DDR (1.4 MiB of weights exceed the 512 KiB
  # ITCM), arena in DTCM; the board's linker script, stack painted at reset.
  set(SQHOI_WEIGHTS_REGION DDR)
  set(SQHOI_FRAMES_REGION DDR)
  set(SQHOI_ARENA_REGION DTCM)
  configure_file(${board_dir}/mps3_an547.ld.in ${CMAKE_CURRENT_BINARY_DIR}/sqhoi_consumer.ld @ONLY)
  set_target_properties(sqhoi_consumer PROPERTIES SUFFIX .elf LINK_DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/sqhoi_consumer.ld)
  target_link_options(sqhoi_consumer PRIVATE -nostartfiles -T ${CMAKE_CURRENT_BINARY_DIR}/sqhoi_consumer.ld
    -Wl,-Map=$<TARGET_FILE_DIR:sqhoi_consumer>/sqhoi_consumer.map -Wl,--no-warn-rwx-segments)
  find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
  add_test(NAME consumer_runs_edge_trained_16x8
    COMMAND ${CMAKE_COMMAND} -DQEMU=${QEMU_SYSTEM_ARM} -DELF=$<TARGET_FILE:sqhoi_consumer> -DEXPECT=pass
            -P ${board_dir}/run_on_qemu.cmake)
  # Flash and RAM of the whole image by section (code, weights, clip, data, arena, bss, stack).
  find_program(ARM_SIZE NAMES arm-none-eabi-size REQUIRED)
  add_test(NAME consumer_size_report
    COMMAND ${CMAKE_COMMAND} -DSIZE=${ARM_SIZE} -DELF=$<TARGET_FILE:sqhoi_consumer> -P ${board_dir}/size_report.cmake)
else()
  # On Linux directly, or through the toolchain's CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64).
  add_test(NAME consumer_runs_edge_trained_16x8 COMMAND sqhoi_consumer)
endif()
# Exit 0 only when the checksum equals golden.txt (main.cpp; run_on_qemu.cmake checks exit and text).
set_tests_properties(consumer_runs_edge_trained_16x8 PROPERTIES TIMEOUT 600 FAIL_REGULAR_EXPRESSION "checksum MISMATCH")
