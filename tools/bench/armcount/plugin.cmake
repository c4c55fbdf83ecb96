# sqhoi_armcount_plugin(<out var>): builds armcount_plugin.so (the qemu TCG
# plugin, host code) with the host C compiler in any build, cross or not: the
# aarch64 preset (tools/bench/armcount) and the Cortex-M55 one (qemu-system-arm)
# both load it. Defines the target sqhoi_armcount_plugin; <out var> = the .so.
function(sqhoi_armcount_plugin out)
  set(so ${CMAKE_BINARY_DIR}/tools/bench/armcount/armcount_plugin.so)
  if(NOT TARGET sqhoi_armcount_plugin)
    # The host compiler, never the cross one (NO_CMAKE_FIND_ROOT_PATH: toolchains may restrict programs).
    find_program(SQHOI_HOST_CC NAMES cc gcc clang NO_CMAKE_FIND_ROOT_PATH REQUIRED)
    set(src ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/armcount_plugin.c)
    add_custom_command(OUTPUT ${so}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/tools/bench/armcount
      COMMAND ${SQHOI_HOST_CC} -std=c11 -O2 -shared -fPIC -fvisibility=hidden -Wall -Wextra -Werror -o ${so} ${src}
      DEPENDS ${src}
      COMMENT "armcount: the qemu plugin (host ${SQHOI_HOST_CC})"
      VERBATIM)
    add_custom_target(sqhoi_armcount_plugin ALL DEPENDS ${so})
  endif()
  set(${out} ${so} PARENT_SCOPE)
endfunction()
