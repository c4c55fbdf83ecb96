# sqhoi-bench: per-frame latency, per-layer table and fraction of the ISA
# peak for the linked model packages. Added from the top level (not from
# tools/, which is desktop only) so the aarch64 preset builds it too; the
# core is OpenCV-free, --plot is compiled in only for desktop builds.

set(bench_targets "")
foreach(name edge edge_trained edge_trained_16x8 paper)
  # Target packages of a model (models/CMakeLists.txt: _vnni on x86-64, _dotprod on aarch64) first:
  # FindBenchPackage takes the first one this CPU runs.
  foreach(package ${name}_vnni ${name}_dotprod ${name})
    if(TARGET sqhoi_model_${package})
      set_target_properties(sqhoi_model_${package} PROPERTIES SQHOI_BENCH_MODEL ${name})
      list(APPEND bench_targets sqhoi_model_${package})
    endif()
  endforeach()
endforeach()
# The same table sqhoi_add_bench() generates for a user's packages (cmake/sqhoi_add_model.cmake).
set(bench_models_cpp ${CMAKE_CURRENT_BINARY_DIR}/bench_models.cpp)
sqhoi_bench_models_source(${bench_models_cpp} ${bench_targets})

add_library(sqhoi_bench_core STATIC profile.cpp peak.cpp report.cpp ${bench_models_cpp})
target_include_directories(sqhoi_bench_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(sqhoi_bench_core PUBLIC sqhoi_runtime ${bench_targets} Threads::Threads)
sqhoi_desktop_target(sqhoi_bench_core)

find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(SQHOI_DESKTOP AND OpenCV_FOUND)
  add_executable(sqhoi-bench main.cpp plot.cpp)
  target_include_directories(sqhoi-bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(sqhoi-bench PRIVATE sqhoi_bench_core ${OpenCV_LIBS})
else()
  add_executable(sqhoi-bench main.cpp plot_stub.cpp)
  target_link_libraries(sqhoi-bench PRIVATE sqhoi_bench_core)
endif()
sqhoi_desktop_target(sqhoi-bench)

if(SQHOI_TESTS)
  # Here, not in a tests/ suite: this folder is added after tests/.
  sqhoi_add_test(test_bench_samples SOURCES ${PROJECT_SOURCE_DIR}/tests/bench/test_samples.cpp
                 LIBS sqhoi_bench_core LABELS bench)
endif()

if(SQHOI_TESTS AND TARGET sqhoi_model_edge)
  # The emulator (cross builds) as one argument; the script splits it again.
  string(REPLACE ";" "|" emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
  add_test(NAME bench.edge_json_fields
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:sqhoi-bench> "-DEMULATOR=${emulator}" -DMODE=json
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/edge_bench.json -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.cmake)
  add_test(NAME bench.rejects_bad_arguments
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:sqhoi-bench> "-DEMULATOR=${emulator}" -DMODE=bad
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.cmake)
  set_tests_properties(bench.edge_json_fields bench.rejects_bad_arguments PROPERTIES LABELS bench TIMEOUT 300)
endif()
