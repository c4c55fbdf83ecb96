# The memory report of one model package for one target (run by
# sqhoi_add_model before its library is archived):
#   flash = the package objects' text + data (GNU size, Berkeley): the weights
#           blob (kWeightsBytes) and the plan (its code and constant tables);
#   RAM   = kArenaBytes (the one arena, ring and kernel scratch included).
# Writes OUT; fails naming the numbers when MAX_FLASH / MAX_ARENA
# (bytes, optional) are exceeded. The runtime and kernels code and the stack
# are the firmware's (its link map and stack high-water: docs/cross.md).
# cmake -DSIZE=<size> -DOBJECTS=<a.o|b.o> -DHEADER=<name>_model.hpp -DNAME=<name> -DLIB=<target>
#       -DOUT=<file> -DSYSTEM=<system/processor> [-DMAX_FLASH=<n>] [-DMAX_ARENA=<n>] -P sqhoi_package_memory.cmake
cmake_minimum_required(VERSION 3.25)
string(REPLACE "|" ";" objects "${OBJECTS}")
execute_process(COMMAND ${SIZE} -B ${objects} OUTPUT_VARIABLE berkeley ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sqhoi package memory (${LIB}): ${SIZE} failed: ${err}")
endif()
set(flash 0)
string(REPLACE "\n" ";" lines "${berkeley}")
foreach(line IN LISTS lines)
  if(line MATCHES "^[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)[ \t]")
    math(EXPR flash "${flash} + ${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")
  endif()
endforeach()
file(READ ${HEADER} header)
foreach(c ArenaBytes RingBytes WeightsBytes)
  if(NOT header MATCHES "k${c} = ([0-9]+);")
    message(FATAL_ERROR "sqhoi package memory (${LIB}): no k${c} in ${HEADER}")
  endif()
  set(${c} ${CMAKE_MATCH_1})
endforeach()
math(EXPR plan "${flash} - ${WeightsBytes}")
set(report "sqhoi package memory: ${NAME} (${LIB}) for ${SYSTEM}, bytes
  flash total            ${flash}
    weights blob         ${WeightsBytes}
    plan code + tables   ${plan}
  RAM arena              ${ArenaBytes}
    of which frame ring  ${RingBytes}
")
file(WRITE ${OUT} "${report}")
set(failures "")
if(MAX_FLASH AND flash GREATER MAX_FLASH)
  string(APPEND failures "  flash ${flash} bytes (weights ${WeightsBytes} + plan ${plan}) exceeds MAX_FLASH_BYTES ${MAX_FLASH}\n")
endif()
if(MAX_ARENA AND ArenaBytes GREATER MAX_ARENA)
  string(APPEND failures "  arena ${ArenaBytes} bytes exceeds MAX_ARENA_BYTES ${MAX_ARENA}\n")
endif()
if(failures)
  message(FATAL_ERROR "sqhoi_add_model(${LIB}): package '${NAME}' over its budget for ${SYSTEM}:\n${failures}")
endif()
