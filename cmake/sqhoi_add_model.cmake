# sqhoi_add_model(TARGET <lib> CHECKPOINT <model.safetensors> CONFIG <config.json>
#                 [NAME <package name>] [CALIBRATION <dir|video|synthetic:N[:SEED]>]
#                 [OBSERVER minmax|percentile|mse] [INT16_STREAMS none|all|<module,...>]
#                 [INT16_LINEARS none|<linear output,...>] [SPLIT_TOKEN_ROWS] [INT16_BACKBONE]
#                 [SIM_CLIPS <n>] [CODEGEN_TARGET <target>] [THREADS <n>]
#                 [MAX_ARENA_BYTES <n>] [MAX_FLASH_BYTES <n>] [DEPENDS <file or target>...])
# Runs sqhoi-codegen at build time into ${CMAKE_CURRENT_BINARY_DIR}/<lib>/ and
# defines the static library <lib> (the plan + the .incbin weights blob) with
# <name>_model.hpp on its include path, linked to sqhoi::runtime. The package is
# regenerated when the checkpoint, config, calibration files or sqhoi-codegen
# change. SIM_CLIPS (default 2) clips are replayed through the int8 runtime for
# the report's per-tensor errors; 0 skips it (the paper backbone on scalar
# kernels is slow). INT16_STREAMS and INT16_LINEARS (default none) are
# sqhoi-codegen's --int16-streams and --int16-linears, SPLIT_TOKEN_ROWS its
# --split-token-rows, INT16_BACKBONE its --int16-backbone, CODEGEN_TARGET
# (default portable) its --target: portable, x86-avx512vnni, x86-avx2 or
# aarch64-dotprod (docs/codegen.md; TARGET names the library). The library's
# SQHOI_PACKAGE_TARGET property holds the codegen target. THREADS (default 1)
# is --threads: the parallel conv tasks the arena's scratch is planned for.
# MAX_ARENA_BYTES / MAX_FLASH_BYTES: the build fails, naming the numbers, when
# the package's arena (kArenaBytes) or its flash (weights blob + the plan
# object's code and tables, measured with the target's `size`) exceed them.
#
# Which sqhoi-codegen runs (it always runs on the build host), first found of:
#   1. the sqhoi-codegen target of this build (a host build of sqhoi, or
#      add_subdirectory(sqhoi) in a host project with SQHOI_DESKTOP on);
#   2. the cache variable SQHOI_CODEGEN_EXECUTABLE (a host sqhoi-codegen);
#   3. the imported sqhoi::codegen of the host tools package sqhoiTools
#      (find_package(sqhoi) looks for it; -DsqhoiTools_DIR=<host prefix>/lib/cmake/sqhoiTools
#      or the host prefix in CMAKE_PREFIX_PATH).
# Otherwise sqhoi_add_model fails at configure time saying so. Including this
# file again (find_package in several directories) only redefines the same things.

set(SQHOI_CODEGEN_EXECUTABLE "" CACHE FILEPATH
    "Host sqhoi-codegen for sqhoi_add_model (cross builds); empty: this build's target or the sqhoiTools package")
set(SQHOI_SYNTH_EXECUTABLE "" CACHE FILEPATH
    "Host sqhoi-synth for sqhoi_add_synth_calibration (cross builds); empty: this build's target or sqhoiTools")

# _sqhoi_host_tool(<out command> <out dependency> <target> <imported> <cache var> <caller>)
# SQHOI_BUILDS_HOST_TOOLS: set by sqhoi's own CMakeLists when this build defines
# sqhoi-codegen and sqhoi-synth (maybe after the call: models/ precedes tools/).
function(_sqhoi_host_tool out_cmd out_dep target imported var caller)
  if(TARGET ${target} OR SQHOI_BUILDS_HOST_TOOLS)
    set(${out_cmd} $<TARGET_FILE:${target}> PARENT_SCOPE)
    set(${out_dep} ${target} PARENT_SCOPE)
  elseif(${var})
    if(NOT EXISTS "${${var}}" OR IS_DIRECTORY "${${var}}")
      message(FATAL_ERROR "${caller}: ${var} is '${${var}}', which is not a file (a host build's "
                          "bin/${target}, e.g. <host prefix>/bin/${target})")
    endif()
    set(${out_cmd} ${${var}} PARENT_SCOPE)
    set(${out_dep} ${${var}} PARENT_SCOPE)
  elseif(TARGET ${imported})
    set(${out_cmd} $<TARGET_FILE:${imported}> PARENT_SCOPE)
    set(${out_dep} $<TARGET_FILE:${imported}> PARENT_SCOPE)
  else()
    message(FATAL_ERROR "${caller}: no host ${target}. It runs on the build host, also in a cross build: "
                        "install a host build of sqhoi (cmake --install <host build> --prefix <host prefix>) and "
                        "pass -DsqhoiTools_DIR=<host prefix>/lib/cmake/sqhoiTools, or set ${var}="
                        "<host prefix>/bin/${target}")
  endif()
endfunction()

function(sqhoi_add_model)
  cmake_parse_arguments(M "SPLIT_TOKEN_ROWS;INT16_BACKBONE"
    "TARGET;NAME;CHECKPOINT;CONFIG;CALIBRATION;OBSERVER;INT16_STREAMS;INT16_LINEARS;SIM_CLIPS;CODEGEN_TARGET;THREADS;MAX_ARENA_BYTES;MAX_FLASH_BYTES"
    "DEPENDS" ${ARGN})
  if(M_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sqhoi_add_model: unknown arguments: ${M_UNPARSED_ARGUMENTS}")
  endif()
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
  foreach(budget MAX_ARENA_BYTES MAX_FLASH_BYTES)
    if(DEFINED M_${budget} AND NOT M_${budget} MATCHES "^[0-9]+$")
      message(FATAL_ERROR "sqhoi_add_model(${M_TARGET}): ${budget} '${M_${budget}}' is not a byte count")
    endif()
  endforeach()
  set(split_flag)
  if(M_SPLIT_TOKEN_ROWS)
    set(split_flag --split-token-rows)
  endif()
  if(M_INT16_BACKBONE)
    list(APPEND split_flag --int16-backbone)
  endif()
  _sqhoi_host_tool(codegen codegen_dep sqhoi-codegen sqhoi::codegen SQHOI_CODEGEN_EXECUTABLE
                   "sqhoi_add_model(${M_TARGET})")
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
  target_link_libraries(${M_TARGET} PUBLIC sqhoi::runtime)
  # The package's own code is freestanding too (the plan is constant data).
  target_compile_options(${M_TARGET} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
  set_target_properties(${M_TARGET} PROPERTIES SQHOI_PACKAGE_DIR ${out} SQHOI_PACKAGE_NAME ${M_NAME}
                        SQHOI_PACKAGE_TARGET ${M_CODEGEN_TARGET})
  _sqhoi_package_memory_check(${M_TARGET} ${out} ${M_NAME} "${M_MAX_FLASH_BYTES}" "${M_MAX_ARENA_BYTES}")
endfunction()

# The memory report of a package for this build's target, written when its
# library is archived: <lib>/<name>_memory.txt (flash: the weights blob and the
# plan object's code + tables, from the target's `size`; RAM: the arena, ring
# included). Runs before the archiver, so a package over its MAX_FLASH_BYTES /
# MAX_ARENA_BYTES budget fails the build (and fails again on the next build).
function(_sqhoi_package_memory_check target out name max_flash max_arena)
  # (CMAKE_CURRENT_FUNCTION_LIST_DIR: this file's directory also when a parent
  # project of add_subdirectory(sqhoi) calls it, where sqhoi's variables are not visible.)
  set(script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/sqhoi_package_memory.cmake)
  # CMake has no CMAKE_SIZE: the binutils `size` beside the archiver (arm-none-eabi-ar -> arm-none-eabi-size).
  get_filename_component(ar_name "${CMAKE_AR}" NAME)
  get_filename_component(ar_dir "${CMAKE_AR}" DIRECTORY)
  string(REGEX REPLACE "(gcc-)?ar$" "size" size_name "${ar_name}")
  find_program(SQHOI_SIZE_${size_name} NAMES ${size_name} size HINTS ${ar_dir})
  if(NOT SQHOI_SIZE_${size_name})
    message(STATUS "sqhoi_add_model(${target}): no ${size_name}; no memory report")
    return()
  endif()
  add_custom_command(TARGET ${target} PRE_LINK
    COMMAND ${CMAKE_COMMAND} -DSIZE=${SQHOI_SIZE_${size_name}} "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:${target}>,|>"
            -DHEADER=${out}/${name}_model.hpp -DNAME=${name} -DLIB=${target} -DOUT=${out}/${name}_memory.txt
            -DSYSTEM=${CMAKE_SYSTEM_NAME}/${CMAKE_SYSTEM_PROCESSOR}
            -DMAX_FLASH=${max_flash} -DMAX_ARENA=${max_arena} -P ${script}
    VERBATIM)
endfunction()

# sqhoi_add_synth_calibration(<out var> CONFIG <config.json> [SEED <n>] [PER_ACTION <n>])
# Calibration clips rendered by the host sqhoi-synth at build time (sqhoi-synth
# dataset --seed SEED --train-per-action PER_ACTION --test-per-action 0; defaults
# 7 and 1, a seed no training dataset uses: docs/synthetic.md) into
# ${CMAKE_CURRENT_BINARY_DIR}/sqhoi_calibration_<SEED>_<PER_ACTION>. Sets <out var>
# to the clips directory (pass it as CALIBRATION) and <out var>_DEPENDS to the
# file to depend on (pass it in DEPENDS). One rule per directory: later calls
# with the same SEED and PER_ACTION reuse it.
function(sqhoi_add_synth_calibration out)
  cmake_parse_arguments(C "" "CONFIG;SEED;PER_ACTION" "" ${ARGN})
  if(NOT C_CONFIG)
    message(FATAL_ERROR "sqhoi_add_synth_calibration: CONFIG is required")
  endif()
  if(NOT C_SEED)
    set(C_SEED 7)
  endif()
  if(NOT C_PER_ACTION)
    set(C_PER_ACTION 1)
  endif()
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/sqhoi_calibration_${C_SEED}_${C_PER_ACTION})
  get_property(done DIRECTORY PROPERTY SQHOI_CALIBRATION_RULES)
  if(NOT dir IN_LIST done)
    _sqhoi_host_tool(synth synth_dep sqhoi-synth sqhoi::synth SQHOI_SYNTH_EXECUTABLE
                     "sqhoi_add_synth_calibration(${C_CONFIG})")
    add_custom_command(
      OUTPUT ${dir}/index.json
      COMMAND ${synth} dataset --config ${C_CONFIG} --out ${dir} --seed ${C_SEED}
              --train-per-action ${C_PER_ACTION} --test-per-action 0
      DEPENDS ${synth_dep} ${C_CONFIG}
      COMMENT "sqhoi-synth: calibration clips (seed ${C_SEED}, ${C_PER_ACTION} per action)"
      VERBATIM)
    set_property(DIRECTORY APPEND PROPERTY SQHOI_CALIBRATION_RULES ${dir})
  endif()
  set(${out} ${dir}/clips PARENT_SCOPE)
  set(${out}_DEPENDS ${dir}/index.json PARENT_SCOPE)
endfunction()

# The lowering of the trained edge checkpoint (docs/parity.md). Split token
# rows and int16 residual streams: the appearance encoder's stream mixes a
# learned token (|x| <= 1) with backbone features (up to 2e4); under one scale
# the token is lost. The hand head's one output scale spans radians and metres
# (int8 steps are 2 cm); theta_raw likewise mixes exponents, sizes, angles and
# translations. The geometric decoder's branch outputs (attention out_proj, FFN
# fc2) join its int16 stream (up to 4e4) in int16 too: float-vs-int8 object
# Chamfer 19.5 -> 10.6 mm on S0.
# sqhoi_trained_recipe() sets SQHOI_TRAINED_RECIPE_{OBSERVER,INT16_STREAMS,
# INT16_LINEARS,CALIBRATION_SEED,CALIBRATION_PER_ACTION} in the caller's scope (a
# macro: sqhoi_add_trained_model calls it too, so a parent project of
# add_subdirectory(sqhoi), which does not see sqhoi's variables, gets the recipe).
macro(sqhoi_trained_recipe)
  set(SQHOI_TRAINED_RECIPE_OBSERVER minmax)
  set(SQHOI_TRAINED_RECIPE_INT16_STREAMS all)
  set(_sqhoi_linears hand_mlp.fc3 theta_raw)
  foreach(_sqhoi_layer 0 1)
    foreach(_sqhoi_linear self_attn.out_proj cross_attn.out_proj ffn.fc2)
      list(APPEND _sqhoi_linears geo_decoder.layers.${_sqhoi_layer}.${_sqhoi_linear})
    endforeach()
  endforeach()
  string(REPLACE ";" "," SQHOI_TRAINED_RECIPE_INT16_LINEARS "${_sqhoi_linears}")
  unset(_sqhoi_linears)
  set(SQHOI_TRAINED_RECIPE_CALIBRATION_SEED 7)
  set(SQHOI_TRAINED_RECIPE_CALIBRATION_PER_ACTION 1)
endmacro()
sqhoi_trained_recipe()

# sqhoi_add_trained_model(TARGET <lib> CHECKPOINT_DIR <dir> [NAME <name>] [INT16_BACKBONE]
#                         [OBSERVER ..] [INT16_STREAMS ..] [INT16_LINEARS ..] [NO_SPLIT_TOKEN_ROWS]
#                         [CALIBRATION_PER_ACTION <n>] [other sqhoi_add_model arguments])
# A trained checkpoint directory (model.safetensors, config.json) packaged with
# the trained edge recipe above: calibration on sqhoi-synth clips (seed 7, one
# per action, rendered at build time by sqhoi_add_synth_calibration), split token
# rows, int16 streams and linears. sqhoi's models/ builds edge_trained and
# edge_trained_16x8 with it, so a firmware project calling it on the same
# checkpoint gets the same package, byte for byte. The host tools package sets
# SQHOI_TRAINED_EDGE_DIR to the installed copy of models/trained/edge.
function(sqhoi_add_trained_model)
  cmake_parse_arguments(T "NO_SPLIT_TOKEN_ROWS" "TARGET;CHECKPOINT_DIR;OBSERVER;INT16_STREAMS;INT16_LINEARS;CALIBRATION_PER_ACTION"
                        "" ${ARGN})
  foreach(required TARGET CHECKPOINT_DIR)
    if(NOT T_${required})
      message(FATAL_ERROR "sqhoi_add_trained_model: ${required} is required")
    endif()
  endforeach()
  foreach(file model.safetensors config.json)
    if(NOT EXISTS ${T_CHECKPOINT_DIR}/${file})
      message(FATAL_ERROR "sqhoi_add_trained_model(${T_TARGET}): no ${T_CHECKPOINT_DIR}/${file}")
    endif()
  endforeach()
  sqhoi_trained_recipe()
  foreach(option OBSERVER INT16_STREAMS INT16_LINEARS CALIBRATION_PER_ACTION)
    if(NOT T_${option})
      set(T_${option} ${SQHOI_TRAINED_RECIPE_${option}})
    endif()
  endforeach()
  set(split SPLIT_TOKEN_ROWS)
  if(T_NO_SPLIT_TOKEN_ROWS)
    set(split)
  endif()
  sqhoi_add_synth_calibration(calibration CONFIG ${T_CHECKPOINT_DIR}/config.json
    SEED ${SQHOI_TRAINED_RECIPE_CALIBRATION_SEED} PER_ACTION ${T_CALIBRATION_PER_ACTION})
  sqhoi_add_model(TARGET ${T_TARGET} ${T_UNPARSED_ARGUMENTS}
    CHECKPOINT ${T_CHECKPOINT_DIR}/model.safetensors
    CONFIG ${T_CHECKPOINT_DIR}/config.json
    CALIBRATION ${calibration}
    OBSERVER ${T_OBSERVER}
    INT16_STREAMS ${T_INT16_STREAMS}
    INT16_LINEARS ${T_INT16_LINEARS}
    ${split}
    DEPENDS ${calibration_DEPENDS})
endfunction()

# sqhoi-bench's sources: the source tree's tools/bench (sqhoi's own build or
# add_subdirectory), else the installed copy in <prefix>/share/sqhoi/bench.
function(_sqhoi_bench_root out)
  if(EXISTS ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../tools/bench/sqhoi_bench/main.cpp)
    get_filename_component(root ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/.. ABSOLUTE)
  else()
    get_filename_component(root ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../../../share/sqhoi/bench ABSOLUTE)
  endif()
  set(${out} ${root} PARENT_SCOPE)
endfunction()

# sqhoi_bench_models_source(<out .cpp> <package lib>...): the table of linked
# packages sqhoi-bench's FindBenchPackage reads (tools/bench/sqhoi_bench/bench_models.hpp).
# `--model NAME` is a library's SQHOI_BENCH_MODEL property, else its package
# name; a model with several packages takes the first whose target this CPU runs.
function(sqhoi_bench_models_source out)
  set(includes "")
  set(entries "")
  foreach(lib ${ARGN})
    get_target_property(package ${lib} SQHOI_PACKAGE_NAME)
    if(NOT package)
      message(FATAL_ERROR "sqhoi bench: '${lib}' is not a model package library (sqhoi_add_model)")
    endif()
    get_target_property(model ${lib} SQHOI_BENCH_MODEL)
    if(NOT model)
      set(model ${package})
    endif()
    string(APPEND includes "#include \"${package}_model.hpp\"\n")
    string(APPEND entries "      {\"${model}\", \"${package}\", &sqhoi_models::${package}::plan},\n")
  endforeach()
  file(CONFIGURE OUTPUT ${out} CONTENT "// Generated by sqhoi_bench_models_source (cmake/sqhoi_add_model.cmake): the linked model packages.
#include \"tools/bench/sqhoi_bench/bench_models.hpp\"

#include \"runtime/target.hpp\"
${includes}
namespace sqhoi::bench {
namespace {
const BenchPackage kPackages[] = {
${entries}      {nullptr, nullptr, nullptr}};
}  // namespace

const BenchPackage* FindBenchPackage(const std::string& model, bool portable) {
  for (const BenchPackage* e = kPackages; e->model != nullptr; ++e) {
    if (model != e->model) continue;
    const Target target = e->plan().target;
    if (portable ? target == Target::kPortable : kernels::KernelVariantSupported(FindTarget(target)->isa)) return e;
  }
  return nullptr;
}

std::string BenchModelNames() {
  std::string s;
  for (const BenchPackage* e = kPackages; e->model != nullptr; ++e)
    if (e == kPackages || std::string(e->model) != e[-1].model) s += (s.empty() ? \"\" : \", \") + std::string(e->model);
  return s.empty() ? \"none\" : s;
}

}  // namespace sqhoi::bench
")
endfunction()

# sqhoi_add_bench(TARGET <exe> PACKAGES <package lib>...): a sqhoi-bench for a
# project's own model packages (per-frame latency, per-layer table, fraction of
# the ISA peak, --json; docs/bench.md): `<exe> --model <package name>`. Hosted
# targets only (Linux; aarch64 runs under the toolchain's emulator); no --plot.
function(sqhoi_add_bench)
  cmake_parse_arguments(B "" "TARGET" "PACKAGES" ${ARGN})
  if(NOT B_TARGET OR NOT B_PACKAGES)
    message(FATAL_ERROR "sqhoi_add_bench: TARGET and PACKAGES are required")
  endif()
  if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
    message(FATAL_ERROR "sqhoi_add_bench(${B_TARGET}): sqhoi-bench needs an OS (threads, a clock); "
                        "${CMAKE_SYSTEM_PROCESSOR} bare metal has none")
  endif()
  _sqhoi_bench_root(root)
  set(src ${root}/tools/bench/sqhoi_bench)
  if(NOT EXISTS ${src}/main.cpp)
    message(FATAL_ERROR "sqhoi_add_bench(${B_TARGET}): no sqhoi-bench sources at ${src}")
  endif()
  set(models_cpp ${CMAKE_CURRENT_BINARY_DIR}/${B_TARGET}_bench_models.cpp)
  sqhoi_bench_models_source(${models_cpp} ${B_PACKAGES})
  find_package(Threads REQUIRED)
  add_executable(${B_TARGET} ${src}/main.cpp ${src}/plot_stub.cpp ${src}/profile.cpp ${src}/peak.cpp
                 ${src}/report.cpp ${models_cpp})
  target_include_directories(${B_TARGET} PRIVATE ${root})
  target_link_libraries(${B_TARGET} PRIVATE ${B_PACKAGES} sqhoi::runtime sqhoi::kernels Threads::Threads)
  target_compile_features(${B_TARGET} PRIVATE cxx_std_20)
endfunction()
