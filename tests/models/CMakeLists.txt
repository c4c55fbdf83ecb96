# Suites over the generated model packages (sqhoi_add_model in models/):
# streaming == offline bit for bit, warm-up, zero heap with the real kernels,
# one paper infer, and edge parity against the float reference.
if(TARGET sqhoi_model_edge)
  sqhoi_add_test(test_edge_package SOURCES test_edge_package.cpp LIBS sqhoi_tools_common sqhoi_model_edge LABELS models)
  sqhoi_add_test(test_plan_mutation SOURCES test_plan_mutation.cpp LIBS sqhoi_tools_common sqhoi_model_edge LABELS models)
  add_test(NAME parity_edge COMMAND sqhoi-parity --model edge
           --clips ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/golden.safetensors --synthetic 3
           --json ${CMAKE_CURRENT_BINARY_DIR}/parity_edge.json
           --min-tensor-sqnr-db 14 --min-tensor-cosine 0.98 --min-logit-cosine 0.95
           --min-top1-agreement 0.66 --max-theta-error 0.5 --max-joint-error-mm 20)
  set_tests_properties(parity_edge PROPERTIES LABELS "models;parity" TIMEOUT 600)
  # The bad-input suite: one case per class of bad input (deep JSON, numbers in files, the wrong
  # kind of file, bad weights, flags, media, --help), each a clear error or its documented success,
  # none a crash or a hang; it prints the table of docs/fuzzing.md. Sanitized in the debug preset.
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME tools.bad_input_suite
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_suite.py
                   --tool codegen=$<TARGET_FILE:sqhoi-codegen> --tool golden=$<TARGET_FILE:sqhoi-golden>
                   --tool parity=$<TARGET_FILE:sqhoi-parity> --tool demo=$<TARGET_FILE:sqhoi-demo>
                   --tool synth=$<TARGET_FILE:sqhoi-synth> --tool render=$<TARGET_FILE:sqhoi-geometry-render>
                   --tool bench=$<TARGET_FILE:sqhoi-bench>
                   --source ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/bad_input)
  set_tests_properties(tools.bad_input_suite PROPERTIES LABELS "models;tools" TIMEOUT 1200)
endif()
if(TARGET sqhoi_model_edge_trained)
  sqhoi_add_test(test_task_tools SOURCES test_task_tools.cpp LIBS sqhoi_tools_common LABELS models)
  target_compile_definitions(test_task_tools PRIVATE SQHOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Task-level parity of the trained checkpoint on the whole S0 test split (288 clips, rendered
  # in memory; docs/parity.md), in its two lowerings. Both share split token rows, int16
  # residual streams, the int16 hand head, theta_raw and geo decoder branch outputs.
  #
  # parity_edge_trained_16x8 (the 16x8 backbone: int16 activations from conv1 to the int16
  # frame features and ring) is held to issue 8's targets: action drop <= 0.5 points,
  # agreement >= 99% on every head, MEPE increase <= 0.5 mm. Measured: action drop 0.35,
  # agreement 286 / 288 / 287 (action / verb / noun), MEPE +0.03 mm, joints 1.9 mm mean,
  # theta max error 0.152 (euler_x of one clip; theta L1 +0.0008), hence its theta bound 0.2.
  #
  # parity_edge_trained (all-int8 activations outside the int16 streams and heads) guards
  # against regressions: measured action drop -1.04 (int8 better), agreement 285 / 288 / 286,
  # MEPE +0.01 mm, theta max error 0.124, joints 2.3 mm; its agreement bound 0.975 is not
  # the 99% target, which only the 16x8 lowering meets.
  set(trained_parity --synth-test 288 --max-action-top1-drop 0.5 --min-top1-agreement 0.975)
  set(trained_16x8_parity --synth-test 288 --max-action-top1-drop 0.5 --min-top1-agreement 0.99)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    # -O0 + sanitizers: 288 clips outrun the 600 s timeout (measured), so the same paths run on
    # the first 36 clips (one per action), where one clip is 2.8 points. Measured (same bits
    # as release): int8 action drop -2.78, agreement 35 / 36 / 36, MEPE -0.21 mm, theta 0.080;
    # 16x8 action drop 0, agreement 36 / 36 / 36, MEPE -0.27 mm, theta 0.152.
    set(trained_parity --synth-test 36 --max-action-top1-drop 3 --min-top1-agreement 0.9)
    set(trained_16x8_parity --synth-test 36 --max-action-top1-drop 3 --min-top1-agreement 0.9)
  endif()
  add_test(NAME parity_edge_trained COMMAND sqhoi-parity --model edge_trained ${trained_parity}
           --json ${CMAKE_CURRENT_BINARY_DIR}/parity_edge_trained.json --show 0
           --max-mepe-increase-mm 0.5 --max-theta-error 0.15 --max-joint-error-mm 6)
  set_tests_properties(parity_edge_trained PROPERTIES LABELS "models;parity" TIMEOUT 600)
  add_test(NAME parity_edge_trained_16x8 COMMAND sqhoi-parity --model edge_trained_16x8 ${trained_16x8_parity}
           --json ${CMAKE_CURRENT_BINARY_DIR}/parity_edge_trained_16x8.json --show 0
           --max-mepe-increase-mm 0.5 --max-theta-error 0.2 --max-joint-error-mm 6)
  set_tests_properties(parity_edge_trained_16x8 PROPERTIES LABELS "models;parity" TIMEOUT 600)
  # The same package on a fresh sample: 576 clips rendered from dataset seed 9, which neither
  # training (seed 1) nor calibration (seed 7) used (docs/parity.md, "Fresh samples"). Measured:
  # agreement 569 / 576 / 572 (action / verb / noun), action top-1 +0.35, MEPE +0.04 mm, theta
  # max error 0.170, joints 1.9 mm mean. Its agreement bound 0.985 (568 of 576) guards against
  # regressions; issue 14's 99.5% is not met yet. Not under the debug preset (576 clips at -O0).
  if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
    add_test(NAME parity_edge_trained_16x8_fresh COMMAND sqhoi-parity --model edge_trained_16x8
             --synth-test 576 --synth-seed 9 --synth-train-per-action 0 --synth-test-per-action 16
             --json ${CMAKE_CURRENT_BINARY_DIR}/parity_edge_trained_16x8_fresh.json --show 0
             --max-action-top1-drop 0.5 --min-top1-agreement 0.985 --max-mepe-increase-mm 0.5
             --max-theta-error 0.2 --max-joint-error-mm 6)
    set_tests_properties(parity_edge_trained_16x8_fresh PROPERTIES LABELS "models;parity" TIMEOUT 900)
  endif()
  # The main job end to end on a few frames: overlays, strip and latency plot written.
  set(demo_dir ${CMAKE_CURRENT_BINARY_DIR}/demo_smoke)
  add_test(NAME demo_edge_trained COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:sqhoi-demo> -DDIR=${demo_dir}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/demo_smoke.cmake)
  set_tests_properties(demo_edge_trained PROPERTIES LABELS "models;demo" TIMEOUT 300)
  add_test(NAME demo_rejects_missing_video COMMAND sqhoi-demo --video ${CMAKE_CURRENT_BINARY_DIR}/no_such_video.mp4)
  set_tests_properties(demo_rejects_missing_video PROPERTIES LABELS "models;demo" WILL_FAIL TRUE)
endif()
if(TARGET sqhoi_model_edge_trained_16x8)
  # 50,000 frames of the shipped package (about a minute); under the debug preset's
  # -O0 + sanitizers the same test runs 2,000 (50,000 would outrun the timeout).
  sqhoi_add_test(test_soak SOURCES test_soak.cpp LIBS sqhoi_tools_common sqhoi_model_edge_trained_16x8 LABELS models)
  target_compile_definitions(test_soak PRIVATE SQHOI_SOAK_FRAMES=$<IF:$<CONFIG:Debug>,2000,50000>)
endif()
if(TARGET sqhoi_model_paper)
  sqhoi_add_test(test_paper_package SOURCES test_paper_package.cpp LIBS sqhoi_tools_common sqhoi_model_paper LABELS models)
endif()

# Each x86-avx512vnni package (models/CMakeLists.txt) against the portable
# package of the same checkpoint: packed weights replace the plain ones, and
# every frame is bit-identical (skipped with the reason where the CPU lacks
# VNNI). SCALAR_FRAMES: frames of the scalar-reference comparison.
foreach(pair "edge|3" "edge_trained_16x8|3" "paper|1")
  string(REPLACE "|" ";" pair "${pair}")
  list(GET pair 0 model)
  list(GET pair 1 scalar_frames)
  if(TARGET sqhoi_model_${model} AND TARGET sqhoi_model_${model}_vnni)
    set(test test_packed_${model})
    sqhoi_add_test(${test} SOURCES test_packed_packages.cpp
                   LIBS sqhoi_tools_common sqhoi_model_${model} sqhoi_model_${model}_vnni LABELS models)
    target_compile_definitions(${test} PRIVATE SQHOI_PORTABLE_HEADER="${model}_model.hpp"
                               SQHOI_PACKED_HEADER="${model}_vnni_model.hpp" SQHOI_PORTABLE_NS=sqhoi_models::${model}
                               SQHOI_PACKED_NS=sqhoi_models::${model}_vnni SQHOI_PACKED_SUITE=Packed_${model}
                               SQHOI_SCALAR_FRAMES=${scalar_frames})
  endif()
endforeach()

# A micro package (T 4, 32x32, d 8; every op kind) small enough to stream
# 10,000 frames through the real kernels in seconds for the zero-heap proof.
if(COMMAND sqhoi_add_model AND SQHOI_PYTHON)
  execute_process(COMMAND ${SQHOI_PYTHON} -c "import torch, numpy" RESULT_VARIABLE no_torch OUTPUT_QUIET ERROR_QUIET)
  if(no_torch EQUAL 0)
    set(micro_dir ${CMAKE_CURRENT_BINARY_DIR}/micro_checkpoint)
    add_custom_command(
      OUTPUT ${micro_dir}/model.safetensors ${micro_dir}/config.json
      COMMAND ${SQHOI_PYTHON} ${PROJECT_SOURCE_DIR}/models/sqhoi/export.py
              --config ${CMAKE_CURRENT_SOURCE_DIR}/micro.json --random-init --seed 3 --out ${micro_dir}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro.json
      COMMENT "export.py: seeded random micro checkpoint"
      VERBATIM)
    sqhoi_add_model(TARGET sqhoi_model_micro NAME micro
      CHECKPOINT ${micro_dir}/model.safetensors CONFIG ${micro_dir}/config.json CALIBRATION synthetic:2)
    sqhoi_add_test(test_micro_no_alloc SOURCES test_micro_no_alloc.cpp LIBS sqhoi_tools_common sqhoi_model_micro LABELS models)
  endif()
endif()
