# libFuzzer harnesses (cmake --preset fuzz, clang): the readers of files sqhoi
# did not write (safetensors, config.json, hand model, sqhoi-synth config,
# clips) and ValidatePlan + Init on mutated plan bytes. Each harness treats a
# thrown error as the clear rejection it is; a crash, a sanitizer report, a
# leak or a hang is a finding. scripts/fuzz.sh runs them (CI: a
# bounded time each, starting from the committed seed corpora).
if(NOT SQHOI_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SQHOI_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

add_custom_target(sqhoi_fuzzers)
function(sqhoi_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(sqhoi_fuzzers ${name})
endfunction()

sqhoi_add_fuzzer(fuzz_safetensors sqhoi_codegen_io)
sqhoi_add_fuzzer(fuzz_config sqhoi_codegen_io)
sqhoi_add_fuzzer(fuzz_hand_model sqhoi_codegen_io)
sqhoi_add_fuzzer(fuzz_plan sqhoi_runtime sqhoi_hand_model)
sqhoi_add_fuzzer(fuzz_synth_config sqhoi_synth)
sqhoi_add_fuzzer(fuzz_clip sqhoi_clips)
