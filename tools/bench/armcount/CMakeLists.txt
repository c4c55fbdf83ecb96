# armcount (docs/performance.md, "ARM"): exact instruction counts per package
# and per layer on aarch64 under qemu-aarch64 with a TCG plugin. Added from the
# top level for aarch64 Linux builds (the driver links sqhoi_bench_core).
#   cmake --build --preset aarch64 --target armcount   (writes build/aarch64/armcount.json)
include(${CMAKE_CURRENT_SOURCE_DIR}/plugin.cmake)
sqhoi_armcount_plugin(armcount_plugin)

add_executable(sqhoi-armcount-driver armcount_driver.cpp)
target_link_libraries(sqhoi-armcount-driver PRIVATE sqhoi_bench_core)
sqhoi_desktop_target(sqhoi-armcount-driver)
add_dependencies(sqhoi-armcount-driver sqhoi_armcount_plugin)

find_program(SQHOI_PYTHON3 python3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
string(JOIN " " armcount_qemu ${CMAKE_CROSSCOMPILING_EMULATOR})
set(armcount_models)
foreach(model edge edge_trained_16x8)
  if(TARGET sqhoi_model_${model})
    list(APPEND armcount_models --model ${model})
  endif()
endforeach()
add_custom_target(armcount
  COMMAND ${SQHOI_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/armcount.py --qemu ${armcount_qemu}
          --driver $<TARGET_FILE:sqhoi-armcount-driver> --plugin ${armcount_plugin} ${armcount_models}
          --mca --json ${CMAKE_BINARY_DIR}/armcount.json --work ${CMAKE_CURRENT_BINARY_DIR}/work
  DEPENDS sqhoi-armcount-driver sqhoi_armcount_plugin
  USES_TERMINAL
  VERBATIM)

if(SQHOI_TESTS)
  # The plugin on a guest whose counts are known by construction (classes by encoding, marks).
  add_executable(armcount_known_counts known_counts.S)
  set_source_files_properties(known_counts.S PROPERTIES COMPILE_OPTIONS "-march=armv8.6-a+dotprod+i8mm")
  string(REPLACE ";" "|" armcount_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
  add_test(NAME armcount.plugin_counts_exactly
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${armcount_emulator}" -DPLUGIN=${armcount_plugin}
            -DGUEST=$<TARGET_FILE:armcount_known_counts> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/known_counts.txt
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_known_counts.cmake)
  set_tests_properties(armcount.plugin_counts_exactly PROPERTIES LABELS bench TIMEOUT 60)
  add_dependencies(armcount_known_counts sqhoi_armcount_plugin)
endif()
if(SQHOI_TESTS AND TARGET sqhoi_model_edge)
  # One edge frame: counts exist, NEON convs run sdot, ops + glue = the frame, glue small.
  add_test(NAME armcount.edge_counts_sane
    COMMAND ${SQHOI_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/armcount.py --qemu ${armcount_qemu}
            --driver $<TARGET_FILE:sqhoi-armcount-driver> --plugin ${armcount_plugin} --model edge --frames 1
            --check --json ${CMAKE_CURRENT_BINARY_DIR}/armcount_edge_test.json)
  set_tests_properties(armcount.edge_counts_sane PROPERTIES LABELS bench TIMEOUT 300)
endif()
