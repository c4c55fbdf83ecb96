# Synthetic data generator (tools/synth) and the training smoke test.
if(NOT TARGET sqhoi_synth)
  message(STATUS "sqhoi: synth tests skipped (sqhoi_synth not built)")
  return()
endif()
sqhoi_add_test(test_synth SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_synth.cpp LIBS sqhoi_synth LABELS synth)
target_compile_definitions(test_synth PRIVATE SQHOI_EDGE_CONFIG="${PROJECT_SOURCE_DIR}/models/configs/edge.json")

# Training smoke test: a tiny config, clips from sqhoi-synth, a few Adam steps, loss must drop.
set(SQHOI_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with PyTorch for models/ (never the pyenv one)")
execute_process(COMMAND ${SQHOI_PYTHON} -c "import torch, numpy" RESULT_VARIABLE sqhoi_synth_no_torch OUTPUT_QUIET ERROR_QUIET)
if(sqhoi_synth_no_torch EQUAL 0)
  add_test(NAME python.train_smoke
           COMMAND ${SQHOI_PYTHON} -m unittest -v test_train_smoke
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.train_smoke PROPERTIES LABELS "python;synth" TIMEOUT 300
                       ENVIRONMENT "SQHOI_SYNTH=$<TARGET_FILE:sqhoi-synth>;SQHOI_TMP=${CMAKE_CURRENT_BINARY_DIR}")
  # Resumable training: one-step sessions with --state/--resume give the uninterrupted run's weights, bit for bit.
  add_test(NAME python.train_resume
           COMMAND ${SQHOI_PYTHON} -m unittest -v test_train_resume
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.train_resume PROPERTIES LABELS "python;synth" TIMEOUT 300
                       ENVIRONMENT "SQHOI_SYNTH=$<TARGET_FILE:sqhoi-synth>;SQHOI_TMP=${CMAKE_CURRENT_BINARY_DIR}")
endif()
