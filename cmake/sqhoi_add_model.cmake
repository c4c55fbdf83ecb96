# sqhoi_add_model(TARGET <lib> CHECKPOINT <model.safetensors> CONFIG <config.json>
#                 [NAME <package name>] [CALIBRATION <dir|video|synthetic:N[:SEED]>]
#                 [OBSERVER minmax|percentile|mse] [INT16_STREAMS none|all|<module,...>]
#                 [INT16_LINEARS none|<linear output,...>] [SPLIT_TOKEN_ROWS] [INT16_BACKBONE]
#                 [SIM_CLIPS <n>] [CODEGEN_TARGET <target>] [THREADS <n>] [DEPENDS <file or target>...])
# Runs sqhoi-codegen at build time into ${CMAKE_CURRENT_BINARY_DIR}/<lib>/ and
# defines the static library <lib> (the plan + the .incbin weights blob) with
# <name>_model.hpp on its include path. The package is regenerated when the
# checkpoint, config, calibration files or sqhoi-codegen change. SIM_CLIPS
# (default 2) clips are replayed through the int8 runtime for the report's
# per-tensor errors; 0 skips it (the paper backbone on scalar kernels is slow).
# INT16_STREAMS and INT16_LINEARS (default none) are sqhoi-codegen's
# --int16-streams and --int16-linears, SPLIT_TOKEN_ROWS its --split-token-rows,
# INT16_BACKBONE its --int16-backbone, CODEGEN_TARGET (default portable) its
# --target: portable, x86-avx512vnni, x86-avx2 or aarch64-dotprod
# (docs/codegen.md; TARGET names the library). The library's
# SQHOI_PACKAGE_TARGET property holds the codegen target. THREADS (default 1)
# is --threads: the parallel conv tasks the arena's scratch is planned for.
# Cross builds without the desktop side: set SQHOI_CODEGEN_EXECUTABLE to a host build.
function(sqhoi_add_model)
  cmake_parse_arguments(M "SPLIT_TOKEN_ROWS;INT16_BACKBONE" "TARGET;NAME;CHECKPOINT;CONFIG;CALIBRATION;OBSERVER;INT16_STREAMS;INT16_LINEARS;SIM_CLIPS;CODEGEN_TARGET;THREADS" "DEPENDS" ${ARGN})
  foreach(required TARGET CHECKPOINT CONFIG)
    if(NOT M_${required})
      message(FATAL_ERROR "sqhoi_add_model: ${required} is required")
    endif()
  endforeach()
  if(NOT M_NAME)
    set(M_NAME ${M_TARGET})
  endif()
  if(NOT M_CALIBRATION)
    set(M_CALIBRATION synthetic:8)
  endif()
  if(NOT DEFINED M_SIM_CLIPS)
    set(M_SIM_CLIPS 2)
  endif()
  if(NOT M_OBSERVER)
    set(M_OBSERVER minmax)
  endif()
  if(NOT M_INT16_STREAMS)
    set(M_INT16_STREAMS none)
  endif()
  if(NOT M_INT16_LINEARS)
    set(M_INT16_LINEARS none)
  endif()
  if(NOT M_THREADS)
    set(M_THREADS 1)
  endif()
  if(NOT M_CODEGEN_TARGET)
    set(M_CODEGEN_TARGET portable)
  endif()
  set(split_flag)
  if(M_SPLIT_TOKEN_ROWS)
    set(split_flag --split-token-rows)
  endif()
  if(M_INT16_BACKBONE)
    list(APPEND split_flag --int16-backbone)
  endif()
  if(TARGET sqhoi-codegen)
    set(codegen $<TARGET_FILE:sqhoi-codegen>)
    set(codegen_dep sqhoi-codegen)
  elseif(SQHOI_CODEGEN_EXECUTABLE)
    set(codegen ${SQHOI_CODEGEN_EXECUTABLE})
    set(codegen_dep ${SQHOI_CODEGEN_EXECUTABLE})
  else()
    message(FATAL_ERROR "sqhoi_add_model(${M_TARGET}): no sqhoi-codegen target; set SQHOI_CODEGEN_EXECUTABLE")
  endif()
  set(calibration_deps)
  if(EXISTS ${M_CALIBRATION} AND NOT IS_DIRECTORY ${M_CALIBRATION})
    set(calibration_deps ${M_CALIBRATION})
  endif()

  set(out ${CMAKE_CURRENT_BINARY_DIR}/${M_TARGET})
  set(files ${out}/${M_NAME}_model.hpp ${out}/${M_NAME}_model.cpp ${out}/${M_NAME}_weights.S
            ${out}/${M_NAME}_weights.bin ${out}/${M_NAME}_report.json ${out}/${M_NAME}_report.md)
  add_custom_command(
    OUTPUT ${files}
    COMMAND ${codegen} --checkpoint ${M_CHECKPOINT} --config ${M_CONFIG} --calibration ${M_CALIBRATION}
            --name ${M_NAME} --out ${out} --observer ${M_OBSERVER}
            --int16-streams ${M_INT16_STREAMS} --int16-linears ${M_INT16_LINEARS} ${split_flag} --sim-clips ${M_SIM_CLIPS}
            --target ${M_CODEGEN_TARGET} --threads ${M_THREADS} --quiet
    DEPENDS ${codegen_dep} ${M_CHECKPOINT} ${M_CONFIG} ${calibration_deps} ${M_DEPENDS}
    COMMENT "sqhoi-codegen: model package '${M_NAME}' (${M_CODEGEN_TARGET})"
    VERBATIM)
  add_library(${M_TARGET} STATIC ${out}/${M_NAME}_model.cpp ${out}/${M_NAME}_weights.S)
  # The .S finds the .bin through the assembler's include path; rebuild when it changes.
  set_source_files_properties(${out}/${M_NAME}_weights.S PROPERTIES
    COMPILE_OPTIONS "-Wa,-I${out}" OBJECT_DEPENDS ${out}/${M_NAME}_weights.bin)
  target_include_directories(${M_TARGET} PUBLIC ${out})
  target_link_libraries(${M_TARGET} PUBLIC sqhoi_runtime)
  set_target_properties(${M_TARGET} PROPERTIES SQHOI_PACKAGE_DIR ${out} SQHOI_PACKAGE_NAME ${M_NAME}
                        SQHOI_PACKAGE_TARGET ${M_CODEGEN_TARGET})
endfunction()
