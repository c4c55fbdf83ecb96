# The arm-none-eabi firmware images and their ctests: no-allocator link
# checks, size reports, and (if qemu-system-arm is installed) runs on the
# emulated MPS3 AN547 (Cortex-M55).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  message(FATAL_ERROR "SQHOI_FIRMWARE needs the arm-none-eabi toolchain: cmake --preset cortex-m")
endif()

# The board (cross/board, shared with cross/consumer): vector table, reset,
# semihosting, stack painting; and its linker script template.
set(board_dir ${PROJECT_SOURCE_DIR}/cross/board)
add_library(sqhoi_firmware_board OBJECT ${board_dir}/mps3_an547.c)
sqhoi_freestanding_target(sqhoi_firmware_board)

# sqhoi_firmware_executable(<name> SOURCES .. [LIBS ..] [WEIGHTS_REGION ITCM|SRAM|DDR]
#                           [ARENA_REGION DTCM|SRAM|DDR]): an ELF on the AN547 board
# with its own linker script (the regions of the weights and arena sections).
function(sqhoi_firmware_executable name)
  cmake_parse_arguments(F "" "WEIGHTS_REGION;ARENA_REGION" "SOURCES;LIBS" ${ARGN})
  set(SQHOI_WEIGHTS_REGION ITCM)
  set(SQHOI_FRAMES_REGION ITCM)
  set(SQHOI_ARENA_REGION DTCM)
  if(F_WEIGHTS_REGION)
    set(SQHOI_WEIGHTS_REGION ${F_WEIGHTS_REGION})
  endif()
  if(F_ARENA_REGION)
    set(SQHOI_ARENA_REGION ${F_ARENA_REGION})
  endif()
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld)
  configure_file(${board_dir}/mps3_an547.ld.in ${script} @ONLY)
  add_executable(${name} ${F_SOURCES} $<TARGET_OBJECTS:sqhoi_firmware_board>)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${script})
  target_link_options(${name} PRIVATE -nostartfiles -T ${script}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map -Wl,--no-warn-rwx-segments)
endfunction()

set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_no_allocator.cmake)
find_program(SQHOI_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT SQHOI_QEMU_SYSTEM_ARM)
  message(STATUS "qemu-system-arm not found: the firmware is linked and checked, not run")
endif()

# sqhoi_firmware_image(<name> WORKLOAD <source> [LIBS ..] [DEFINES ..] [regions] [NO_SIZE_REPORT]):
# the firmware (main + workload) and its wrong-golden twin, with the ctests
# <name>_links_without_allocator, <name>_size_report (unless NO_SIZE_REPORT: an
# image without weights or arena), <name>_runs_on_cortex_m55_qemu and
# <name>_wrong_golden_fails_on_qemu.
function(sqhoi_firmware_image name)
  cmake_parse_arguments(I "NO_SIZE_REPORT" "WORKLOAD;WEIGHTS_REGION;ARENA_REGION" "LIBS;DEFINES" ${ARGN})
  set(regions)
  if(I_WEIGHTS_REGION)
    list(APPEND regions WEIGHTS_REGION ${I_WEIGHTS_REGION})
  endif()
  if(I_ARENA_REGION)
    list(APPEND regions ARENA_REGION ${I_ARENA_REGION})
  endif()
  foreach(variant ${name} ${name}_wrong_golden)
    sqhoi_firmware_executable(${variant} SOURCES main.cpp ${I_WORKLOAD} LIBS ${I_LIBS} ${regions})
    target_compile_definitions(${variant} PRIVATE ${I_DEFINES})
    sqhoi_freestanding_target(${variant})
  endforeach()
  target_compile_definitions(${name}_wrong_golden PRIVATE SQHOI_FIRMWARE_WRONG_GOLDEN)

  add_test(NAME ${name}_links_without_allocator
    COMMAND ${CMAKE_COMMAND} -DNM=${SQHOI_ARM_NM} -DELF=$<TARGET_FILE:${name}> -P ${check})
  set_tests_properties(${name}_links_without_allocator PROPERTIES LABELS firmware)
  if(NOT I_NO_SIZE_REPORT)
    add_test(NAME ${name}_size_report
      COMMAND ${CMAKE_COMMAND} -DSIZE=${SQHOI_ARM_SIZE} -DELF=$<TARGET_FILE:${name}>
        -P ${board_dir}/size_report.cmake)
    set_tests_properties(${name}_size_report PROPERTIES LABELS firmware)
  endif()
  if(SQHOI_QEMU_SYSTEM_ARM)
    set(run ${CMAKE_COMMAND} -DQEMU=${SQHOI_QEMU_SYSTEM_ARM})
    set(run_script -P ${board_dir}/run_on_qemu.cmake)
    add_test(NAME ${name}_runs_on_cortex_m55_qemu
      COMMAND ${run} -DEXPECT=pass -DELF=$<TARGET_FILE:${name}> ${run_script})
    add_test(NAME ${name}_wrong_golden_fails_on_qemu
      COMMAND ${run} -DEXPECT=mismatch -DELF=$<TARGET_FILE:${name}_wrong_golden> ${run_script})
    set_tests_properties(${name}_runs_on_cortex_m55_qemu ${name}_wrong_golden_fails_on_qemu
      PROPERTIES TIMEOUT 600 LABELS firmware)
  endif()
endfunction()

# The kernel pipeline: everything in the tightly coupled memories.
sqhoi_firmware_image(firmware WORKLOAD workload_pipeline.cpp LIBS sqhoi_firmware_pipeline sqhoi::runtime)
set_target_properties(firmware PROPERTIES OUTPUT_NAME sqhoi_firmware)
set_target_properties(firmware_wrong_golden PROPERTIES OUTPUT_NAME sqhoi_firmware_wrong_golden)

# The generated edge package (when the build has one): its ~2 MiB of weights
# exceed ITCM and SRAM, so they go to DDR; the arena stays in DTCM.
if(TARGET sqhoi_model_edge)
  sqhoi_firmware_image(firmware_edge WORKLOAD workload_model.cpp
    LIBS sqhoi_firmware_model_workload sqhoi_model_edge
    DEFINES SQHOI_FIRMWARE_MODEL_HEADER="edge_model.hpp" SQHOI_FIRMWARE_MODEL_NS=sqhoi_models::edge
    WEIGHTS_REGION DDR)
  set_target_properties(firmware_edge PROPERTIES OUTPUT_NAME sqhoi_firmware_edge)
  set_target_properties(firmware_edge_wrong_golden PROPERTIES OUTPUT_NAME sqhoi_firmware_edge_wrong_golden)
  # One steady-state edge frame on the scalar reference, then on Helium: the
  # two checksums must match (the whole package, bit for bit), and under the
  # armcount plugin its marks give exact instruction counts per op for both
  # (tools/bench/armcount/m55_count.py).
  sqhoi_firmware_image(firmware_edge_count WORKLOAD workload_count.cpp
    LIBS sqhoi_firmware_model_workload sqhoi_model_edge
    DEFINES SQHOI_FIRMWARE_MODEL_HEADER="edge_model.hpp" SQHOI_FIRMWARE_MODEL_NS=sqhoi_models::edge
    WEIGHTS_REGION DDR)
  # Exact instruction counts of that frame under the armcount plugin:
  #   cmake --build --preset cortex-m --target m55_count   (writes build/cortex-m/m55_count.json)
  if(SQHOI_QEMU_SYSTEM_ARM)
    include(${PROJECT_SOURCE_DIR}/tools/bench/armcount/plugin.cmake)
    sqhoi_armcount_plugin(armcount_plugin)
    find_program(SQHOI_PYTHON3 python3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
    set(m55_count ${SQHOI_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/bench/armcount/m55_count.py --plugin ${armcount_plugin}
      --elf $<TARGET_FILE:firmware_edge_count> --nm ${SQHOI_ARM_NM} --qemu ${SQHOI_QEMU_SYSTEM_ARM})
    add_custom_target(m55_count COMMAND ${m55_count} --json ${CMAKE_BINARY_DIR}/m55_count.json
      DEPENDS firmware_edge_count sqhoi_armcount_plugin USES_TERMINAL VERBATIM)
    add_test(NAME m55_count_sane COMMAND ${m55_count} --check --work ${CMAKE_CURRENT_BINARY_DIR}/m55_count)
    set_tests_properties(m55_count_sane PROPERTIES LABELS "firmware;bench" TIMEOUT 600)
  endif()
endif()

# Every SIMD kernel of the build (Helium) against the scalar reference on the
# emulated M55: the variant tests of a build without GoogleTest. Its buffers
# (~400 KiB) live in DTCM; no weights, no arena, so no size report.
sqhoi_firmware_image(firmware_kernel_variants WORKLOAD workload_variants.cpp
  LIBS sqhoi_firmware_pipeline sqhoi::kernels NO_SIZE_REPORT)

# Deliberately allocating firmware: proves the no-allocator check can fail.
sqhoi_firmware_executable(sqhoi_firmware_alloc_canary SOURCES alloc_canary.cpp)
add_test(NAME firmware_allocator_check_catches_malloc
  COMMAND ${CMAKE_COMMAND} -DNM=${SQHOI_ARM_NM} -DELF=$<TARGET_FILE:sqhoi_firmware_alloc_canary> -P ${check})
set_tests_properties(firmware_allocator_check_catches_malloc PROPERTIES
  PASS_REGULAR_EXPRESSION "allocator symbols found: .*_Znwj.*malloc" LABELS firmware)

# Every object of sqhoi_kernels and sqhoi_runtime linked in, without section
# garbage collection: no function of the freestanding layers, used or not,
# may reach an allocator, even through newlib.
sqhoi_firmware_executable(sqhoi_firmware_all_code SOURCES all_code_main.cpp LIBS -Wl,--whole-archive
  $<TARGET_FILE:sqhoi_runtime> $<TARGET_FILE:sqhoi_kernels> -Wl,--no-whole-archive m)
add_dependencies(sqhoi_firmware_all_code sqhoi_runtime sqhoi_kernels)
target_link_options(sqhoi_firmware_all_code PRIVATE -Wl,--no-gc-sections)
add_test(NAME firmware_all_runtime_code_links_without_allocator
  COMMAND ${CMAKE_COMMAND} -DNM=${SQHOI_ARM_NM} -DELF=$<TARGET_FILE:sqhoi_firmware_all_code> -P ${check})
set_tests_properties(firmware_all_runtime_code_links_without_allocator PROPERTIES LABELS firmware)

# The firmware stack is small (16 KiB): no kernel function compiled for the
# Cortex-M55 keeps more than 1 KiB on it (the -fstack-usage files of
# sqhoi_kernels; the same check as the host's kernel_stack_usage test).
add_test(NAME firmware_kernel_stack_usage COMMAND ${CMAKE_COMMAND}
  -DSU_DIR=${PROJECT_BINARY_DIR}/kernels/CMakeFiles/sqhoi_kernels.dir -DLIMIT=1024
  -P ${PROJECT_SOURCE_DIR}/cmake/check_stack_usage.cmake)
set_tests_properties(firmware_kernel_stack_usage PROPERTIES LABELS firmware)

# The installed package for this target (wrong-architecture rejection, the error
# without host tools) and cross/consumer via add_subdirectory: tests/package
# (registered here when the cortex-m preset builds no test suites).
if(NOT SQHOI_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/package/package_tests.cmake)
  sqhoi_add_package_tests()
endif()
