# sqhoi-codegen --target on the edge checkpoint (2 synthetic clips, no
# simulation): each target's header names it; x86-avx512vnni and
# aarch64-dotprod pack every int8-input conv / linear (kPackedWeightsBytes > 0,
# the same byte count: kVnni16x4 and kNeonDot16x4 share their bytes' shape) and
# their blobs replace the plain weights (under 1.1x the portable blob, not
# about 2x); the plain-layout targets (x86-avx2, cortex-m55) have the portable
# blob byte for byte;
# an unknown target is refused naming the choices.
set(common --checkpoint ${CHECKPOINT} --config ${CONFIG} --calibration synthetic:2:5 --sim-clips 0 --name edge --quiet)
foreach(target portable x86-avx512vnni x86-avx2 aarch64-dotprod cortex-m55)
  file(REMOVE_RECURSE ${OUT}/${target})
  execute_process(COMMAND ${CODEGEN} ${common} --target ${target} --out ${OUT}/${target} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "sqhoi-codegen --target ${target} failed (${rc})")
  endif()
  file(READ ${OUT}/${target}/edge_model.hpp header)
  string(FIND "${header}" "kTargetName = \"${target}\";" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "--target ${target}: the header does not name the target:\n${header}")
  endif()
  string(REGEX MATCH "kPackedWeightsBytes = ([0-9]+);" m "${header}")
  set(packed_${target} ${CMAKE_MATCH_1})
  file(SIZE ${OUT}/${target}/edge_weights.bin size_${target})
endforeach()
foreach(target portable x86-avx2 cortex-m55)
  if(NOT packed_${target} EQUAL 0)
    message(FATAL_ERROR "--target ${target}: kPackedWeightsBytes ${packed_${target}}, expected 0")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/portable/edge_weights.bin
                          ${OUT}/${target}/edge_weights.bin RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "--target ${target}: the blob differs from the portable one")
  endif()
endforeach()
math(EXPR limit "${size_portable} * 11 / 10")
foreach(target x86-avx512vnni aarch64-dotprod)
  if(NOT packed_${target} GREATER 0)
    message(FATAL_ERROR "--target ${target}: kPackedWeightsBytes ${packed_${target}}")
  endif()
  if(NOT size_${target} LESS limit)
    message(FATAL_ERROR "--target ${target}: blob ${size_${target}} bytes, portable ${size_portable}: "
                        "the packed weights must replace the plain ones")
  endif()
endforeach()
if(NOT packed_aarch64-dotprod EQUAL packed_x86-avx512vnni)
  message(FATAL_ERROR "--target aarch64-dotprod: kPackedWeightsBytes ${packed_aarch64-dotprod}, "
                      "x86-avx512vnni ${packed_x86-avx512vnni}: the layouts have the same bytes")
endif()
execute_process(COMMAND ${CODEGEN} ${common} --target riscv-v --out ${OUT}/bogus
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
string(FIND "${err}${out}" "x86-avx512vnni" named)
if(rc EQUAL 0 OR named EQUAL -1 OR EXISTS ${OUT}/bogus/edge_model.hpp)
  message(FATAL_ERROR "--target riscv-v: expected a refusal naming the targets (rc ${rc}):\n${err}${out}")
endif()
message(STATUS "targets ok: blob portable ${size_portable}, x86-avx512vnni ${size_x86-avx512vnni}, "
               "aarch64-dotprod ${size_aarch64-dotprod} (${packed_x86-avx512vnni} packed)")
