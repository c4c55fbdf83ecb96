# sqhoi_add_model with a memory budget, against an installed sqhoi and its host
# tools: the edge fixture package (one synthetic calibration clip, no simulation)
# with MAX_ARENA_BYTES / MAX_FLASH_BYTES from the command line.
cmake_minimum_required(VERSION 3.25)
project(sqhoi_budget LANGUAGES C CXX ASM)
find_package(sqhoi 0.1 REQUIRED CONFIG)
sqhoi_add_model(TARGET budget_model NAME budget
  CHECKPOINT ${FIXTURE_DIR}/model.safetensors CONFIG ${FIXTURE_DIR}/config.json
  CALIBRATION synthetic:1 SIM_CLIPS 0 MAX_ARENA_BYTES ${MAX_ARENA} MAX_FLASH_BYTES ${MAX_FLASH})

# With -DBENCH=ON: a sqhoi-bench for this project's package (sqhoi_add_bench), run by its ctest.
if(BENCH)
  sqhoi_add_bench(TARGET budget_bench PACKAGES budget_model)
  enable_testing()
  add_test(NAME budget_bench_runs COMMAND budget_bench --model budget --frames 2 --json ${CMAKE_CURRENT_BINARY_DIR}/bench.json)
  add_test(NAME budget_bench_knows_no_other_model COMMAND budget_bench --model edge --frames 1)
  set_tests_properties(budget_bench_knows_no_other_model PROPERTIES WILL_FAIL ON)
endif()
