# The model packages, generated at build time by sqhoi_add_model():
#   sqhoi_model_edge  — the committed edge checkpoint (tests/fixtures/edge)
#   sqhoi_model_paper — seeded random weights (export.py --random-init --seed 1),
#                       built when /usr/bin/python3 has torch (SQHOI_PAPER_MODEL).
#   sqhoi_model_edge_trained — the trained edge checkpoint (models/trained/edge),
#                       calibrated on sqhoi-synth clips rendered at build time
#                       (desktop builds; a cross-compiled firmware project builds it
#                       with sqhoi_add_trained_model and the host tools: cross/consumer).
#   sqhoi_model_<name>_vnni — on x86-64 hosts, edge, edge_trained_16x8 and paper
#                       again for sqhoi-codegen --target x86-avx512vnni (weights
#                       in the VNNI packed layout; sqhoi-bench runs them where
#                       the CPU has VNNI). Every test links the portable packages.
include(sqhoi_add_model)  # also included by the top level

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(packed_default ON)
else()
  set(packed_default OFF)
endif()
option(SQHOI_VNNI_PACKAGES "Also build x86-avx512vnni packages (NAME_vnni) of edge, edge_trained_16x8 and paper"
       ${packed_default})
# The _vnni packages are sqhoi-bench's: their conv scratch is planned for 2
# threads (sqhoi-bench --threads 2); the portable ones for 1 (smallest arena).
set(vnni_target)
if(SQHOI_VNNI_PACKAGES)
  set(vnni_target CODEGEN_TARGET x86-avx512vnni THREADS 2)
endif()

set(SQHOI_CALIBRATION "synthetic:8" CACHE STRING "Calibration clips of the built packages")

# A firmware build's packages are cortex-m55 packages: only the scalar
# reference runs there, so the arena holds no SIMD kernel scratch.
set(platform_target)
if(SQHOI_FIRMWARE)
  set(platform_target CODEGEN_TARGET cortex-m55)
endif()

sqhoi_add_model(TARGET sqhoi_model_edge NAME edge ${platform_target}
  CHECKPOINT ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/model.safetensors
  CONFIG ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json
  CALIBRATION ${SQHOI_CALIBRATION})
if(SQHOI_VNNI_PACKAGES)
  sqhoi_add_model(TARGET sqhoi_model_edge_vnni NAME edge_vnni ${vnni_target}
    CHECKPOINT ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/model.safetensors
    CONFIG ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json
    CALIBRATION ${SQHOI_CALIBRATION})
endif()

# An aarch64 test build's coverage packages (tests/cross/test_neon_coverage.cpp:
# no op of a shipped package falls back to the scalar reference on either
# aarch64 target): edge for aarch64-dotprod, and the shipped edge_trained_16x8
# (the cross/consumer recipe) for portable and aarch64-dotprod. With
# sqhoi_model_edge_trained_16x8 defined, tests/firmware also checks the
# consumer's committed golden on aarch64.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$" AND SQHOI_TESTS AND NOT SQHOI_DESKTOP)
  sqhoi_add_model(TARGET sqhoi_model_edge_dotprod NAME edge_dotprod CODEGEN_TARGET aarch64-dotprod
    CHECKPOINT ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/model.safetensors
    CONFIG ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json
    CALIBRATION ${SQHOI_CALIBRATION})
  sqhoi_add_trained_model(TARGET sqhoi_model_edge_trained_16x8 NAME edge_trained_16x8
    CHECKPOINT_DIR ${PROJECT_SOURCE_DIR}/models/trained/edge INT16_BACKBONE)
  sqhoi_add_trained_model(TARGET sqhoi_model_edge_trained_16x8_dotprod NAME edge_trained_16x8_dotprod
    CHECKPOINT_DIR ${PROJECT_SOURCE_DIR}/models/trained/edge INT16_BACKBONE CODEGEN_TARGET aarch64-dotprod)
endif()

# The trained packages: sqhoi_add_trained_model (cmake/sqhoi_add_model.cmake) holds
# their recipe (calibration on one sqhoi-synth clip per action from a seed the
# training dataset does not use, docs/synthetic.md; split token rows, int16
# streams and linears, docs/parity.md), the same one a firmware project gets
# from the installed package. These cache variables override it for experiments.
set(SQHOI_TRAINED_OBSERVER ${SQHOI_TRAINED_RECIPE_OBSERVER} CACHE STRING
    "Range observer of the trained edge package (minmax, percentile, mse)")
option(SQHOI_TRAINED_SPLIT_TOKEN_ROWS "sqhoi-codegen --split-token-rows for the trained edge package" ON)
set(trained_split)
if(NOT SQHOI_TRAINED_SPLIT_TOKEN_ROWS)
  set(trained_split NO_SPLIT_TOKEN_ROWS)
endif()
set(SQHOI_TRAINED_INT16_STREAMS ${SQHOI_TRAINED_RECIPE_INT16_STREAMS} CACHE STRING
    "sqhoi-codegen --int16-streams of the trained edge package")
set(SQHOI_TRAINED_INT16_LINEARS "${SQHOI_TRAINED_RECIPE_INT16_LINEARS}" CACHE STRING
    "sqhoi-codegen --int16-linears of the trained edge package")
set(SQHOI_TRAINED_CALIBRATION_PER_ACTION ${SQHOI_TRAINED_RECIPE_CALIBRATION_PER_ACTION} CACHE STRING
    "Calibration clips per action of the trained edge package")
if(SQHOI_DESKTOP)
  # A trained checkpoint directory (model.safetensors, config.json) packaged as
  # sqhoi_model_<name> with the trained package's calibration and lowering.
  function(sqhoi_add_trained_model_here name dir)
    sqhoi_add_trained_model(TARGET sqhoi_model_${name} NAME ${name} CHECKPOINT_DIR ${dir} ${ARGN}
      OBSERVER ${SQHOI_TRAINED_OBSERVER}
      INT16_STREAMS ${SQHOI_TRAINED_INT16_STREAMS}
      INT16_LINEARS ${SQHOI_TRAINED_INT16_LINEARS}
      CALIBRATION_PER_ACTION ${SQHOI_TRAINED_CALIBRATION_PER_ACTION}
      ${trained_split})
  endfunction()
  sqhoi_add_trained_model_here(edge_trained ${PROJECT_SOURCE_DIR}/models/trained/edge)
  # The same checkpoint and lowering with the 16x8 backbone (docs/parity.md), for
  # sqhoi-parity --model edge_trained_16x8 and its ctest.
  sqhoi_add_trained_model_here(edge_trained_16x8 ${PROJECT_SOURCE_DIR}/models/trained/edge INT16_BACKBONE)
  if(SQHOI_VNNI_PACKAGES)
    sqhoi_add_trained_model_here(edge_trained_16x8_vnni ${PROJECT_SOURCE_DIR}/models/trained/edge INT16_BACKBONE ${vnni_target})
  endif()
  set_property(GLOBAL APPEND PROPERTY SQHOI_EXTRA_TOOL_MODELS
               "edge_trained_16x8|sqhoi_model_edge_trained_16x8|${PROJECT_SOURCE_DIR}/models/trained/edge/model.safetensors|${PROJECT_SOURCE_DIR}/models/trained/edge/config.json|")

  # Further trained checkpoints, lowered and calibrated like edge_trained and linked into the
  # tools (sqhoi-parity --model NAME), e.g. the S1/S2 trainings of docs/parity.md.
  set(SQHOI_EXTRA_TRAINED "" CACHE STRING
      "NAME=DIR;...: checkpoint directories (model.safetensors, config.json) packaged like edge_trained")
  option(SQHOI_EXTRA_TRAINED_16X8 "Also package each SQHOI_EXTRA_TRAINED checkpoint with the 16x8 backbone, as NAME_16x8" OFF)
  foreach(entry ${SQHOI_EXTRA_TRAINED})
    if(NOT entry MATCHES "^([A-Za-z_][A-Za-z0-9_]*)=(.+)$")
      message(FATAL_ERROR "SQHOI_EXTRA_TRAINED: '${entry}' is not NAME=DIR with NAME a C++ identifier")
    endif()
    set(extra_name ${CMAKE_MATCH_1})
    set(extra_dir ${CMAKE_MATCH_2})
    foreach(file model.safetensors config.json)
      if(NOT EXISTS ${extra_dir}/${file})
        message(FATAL_ERROR "SQHOI_EXTRA_TRAINED: ${extra_name}: no ${extra_dir}/${file}")
      endif()
    endforeach()
    sqhoi_add_trained_model_here(${extra_name} ${extra_dir})
    set_property(GLOBAL APPEND PROPERTY SQHOI_EXTRA_TOOL_MODELS
                 "${extra_name}|sqhoi_model_${extra_name}|${extra_dir}/model.safetensors|${extra_dir}/config.json|")
    if(SQHOI_EXTRA_TRAINED_16X8)
      sqhoi_add_trained_model_here(${extra_name}_16x8 ${extra_dir} INT16_BACKBONE)
      set_property(GLOBAL APPEND PROPERTY SQHOI_EXTRA_TOOL_MODELS
                   "${extra_name}_16x8|sqhoi_model_${extra_name}_16x8|${extra_dir}/model.safetensors|${extra_dir}/config.json|")
    endif()
  endforeach()
endif()

# Hosted cross builds (aarch64): the shipped trained 16x8 package as well, its
# calibration clips rendered by the host sqhoi-synth as in a firmware project
# (cross/consumer), so sqhoi-bench and armcount (tools/bench/armcount) count the
# package users ship, and its consumer checksum runs on the target.
# (Unless defined above already, e.g. by a test build's coverage packages.)
if(NOT SQHOI_DESKTOP AND NOT CMAKE_SYSTEM_NAME STREQUAL "Generic" AND SQHOI_SYNTH_EXECUTABLE
   AND EXISTS "${SQHOI_SYNTH_EXECUTABLE}" AND NOT TARGET sqhoi_model_edge_trained_16x8)
  sqhoi_add_trained_model(TARGET sqhoi_model_edge_trained_16x8 NAME edge_trained_16x8
    CHECKPOINT_DIR ${PROJECT_SOURCE_DIR}/models/trained/edge INT16_BACKBONE)
endif()

# Off by default in Debug (ASan, -O0): the paper calibration would take far too long there.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(paper_default OFF)
else()
  set(paper_default ON)
endif()
option(SQHOI_PAPER_MODEL "Build the paper package (needs python3-torch for its random checkpoint)" ${paper_default})
set(SQHOI_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with PyTorch for models/ (never the pyenv one)")
if(SQHOI_PAPER_MODEL)
  execute_process(COMMAND ${SQHOI_PYTHON} -c "import torch, numpy" RESULT_VARIABLE no_torch OUTPUT_QUIET ERROR_QUIET)
  if(no_torch EQUAL 0)
    set(paper_dir ${CMAKE_CURRENT_BINARY_DIR}/paper_checkpoint)
    file(GLOB model_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sqhoi/*.py)
    add_custom_command(
      OUTPUT ${paper_dir}/model.safetensors ${paper_dir}/config.json
      COMMAND ${SQHOI_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sqhoi/export.py
              --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/paper.json --random-init --seed 1 --out ${paper_dir}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/configs/paper.json ${model_py}
      COMMENT "export.py: seeded random paper checkpoint (about 170 MB)"
      VERBATIM)
    sqhoi_add_model(TARGET sqhoi_model_paper NAME paper
      CHECKPOINT ${paper_dir}/model.safetensors
      CONFIG ${paper_dir}/config.json
      CALIBRATION synthetic:2
      SIM_CLIPS 0)
    if(SQHOI_VNNI_PACKAGES)
      sqhoi_add_model(TARGET sqhoi_model_paper_vnni NAME paper_vnni ${vnni_target}
        CHECKPOINT ${paper_dir}/model.safetensors
        CONFIG ${paper_dir}/config.json
        CALIBRATION synthetic:2
        SIM_CLIPS 0)
    endif()
  else()
    message(STATUS "sqhoi: ${SQHOI_PYTHON} has no torch; the paper package is not built")
  endif()
endif()
