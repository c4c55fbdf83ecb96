# Install rules and the exported CMake packages (docs/cross.md):
#   sqhoi      (lib/cmake/sqhoi): sqhoi::kernels, sqhoi::runtime (headers under
#              include/sqhoi, so #include "kernels/quant.hpp" works as in the
#              source tree), sqhoi_add_model() and sqhoi_add_trained_model(); its
#              version file accepts only a project of the same CMAKE_SYSTEM_NAME
#              and CMAKE_SYSTEM_PROCESSOR (one install per target architecture).
#   sqhoiTools (lib/cmake/sqhoiTools, desktop builds only): the host programs
#              sqhoi::codegen and sqhoi::synth, the hand model and the trained edge
#              checkpoint (SQHOI_TRAINED_EDGE_DIR). A cross build finds them on the
#              build host: find_package(sqhoi) looks for sqhoiTools beside itself
#              and then, outside any sysroot, on CMAKE_PREFIX_PATH / sqhoiTools_DIR.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Export the two public libraries and every sqhoi_* library they link, so a
# new internal library (e.g. runtime/geometry) is exported without edits here.
function(sqhoi_collect_exported out)
  set(pending sqhoi_kernels sqhoi_runtime)
  set(found "")
  while(pending)
    list(POP_FRONT pending t)
    if(NOT TARGET ${t} OR t IN_LIST found)
      continue()
    endif()
    get_target_property(aliased ${t} ALIASED_TARGET)
    if(aliased)
      list(APPEND pending ${aliased})
      continue()
    endif()
    list(APPEND found ${t})
    get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
    foreach(d IN LISTS deps)
      if(d MATCHES "^(sqhoi_|sqhoi::)")
        list(APPEND pending ${d})
      endif()
    endforeach()
  endwhile()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

sqhoi_collect_exported(SQHOI_EXPORTED_TARGETS)
foreach(t IN LISTS SQHOI_EXPORTED_TARGETS)
  string(REGEX REPLACE "^sqhoi_" "" export_name ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
endforeach()

install(TARGETS ${SQHOI_EXPORTED_TARGETS} EXPORT sqhoiTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sqhoi)
foreach(dir kernels runtime)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sqhoi/${dir}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()

set(SQHOI_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sqhoi)
install(EXPORT sqhoiTargets NAMESPACE sqhoi:: DESTINATION ${SQHOI_CMAKE_DIR})
# The architecture this install is for: the version file compares it with the
# consuming project's (a wrong one is rejected at configure time, not at link).
set(SQHOI_PACKAGE_SYSTEM_NAME ${CMAKE_SYSTEM_NAME})
set(SQHOI_PACKAGE_SYSTEM_PROCESSOR ${CMAKE_SYSTEM_PROCESSOR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sqhoiConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sqhoiConfig.cmake INSTALL_DESTINATION ${SQHOI_CMAKE_DIR})
configure_file(${PROJECT_SOURCE_DIR}/cmake/sqhoiConfigVersion.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sqhoiConfigVersion.cmake @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sqhoiConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/sqhoiConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/sqhoi_add_model.cmake ${PROJECT_SOURCE_DIR}/cmake/sqhoi_package_memory.cmake
  DESTINATION ${SQHOI_CMAKE_DIR})

# sqhoi-bench's sources, for sqhoi_add_bench() in a project on this install.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/bench/sqhoi_bench/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sqhoi/bench/tools/bench/sqhoi_bench
  FILES_MATCHING PATTERN "*.cpp" PATTERN "*.hpp" PATTERN "plot.cpp" EXCLUDE)
# The headers of tools/common it includes (header-only, freestanding-or-std: no desktop libraries).
install(FILES ${PROJECT_SOURCE_DIR}/tools/common/std_thread_parallel_for.hpp ${PROJECT_SOURCE_DIR}/tools/common/status_text.hpp
  DESTINATION ${CMAKE_INSTALL_DATADIR}/sqhoi/bench/tools/common)

# The host tools (desktop builds): programs, their data, and their package.
if(TARGET sqhoi-codegen AND TARGET sqhoi-synth)
  set_target_properties(sqhoi-codegen PROPERTIES EXPORT_NAME codegen)
  set_target_properties(sqhoi-synth PROPERTIES EXPORT_NAME synth)
  install(TARGETS sqhoi-codegen sqhoi-synth EXPORT sqhoiToolsTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # sqhoi-codegen's default --hand-model, found relative to the installed program.
  install(FILES ${PROJECT_SOURCE_DIR}/models/hand/hand_model.json
    DESTINATION ${CMAKE_INSTALL_DATADIR}/sqhoi/hand)
  # The trained, shipped edge checkpoint (docs/parity.md).
  install(FILES ${PROJECT_SOURCE_DIR}/models/trained/edge/model.safetensors
    ${PROJECT_SOURCE_DIR}/models/trained/edge/config.json ${PROJECT_SOURCE_DIR}/models/trained/edge/metrics.json
    DESTINATION ${CMAKE_INSTALL_DATADIR}/sqhoi/models/trained/edge)
  set(SQHOI_TOOLS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sqhoiTools)
  set(SQHOI_TRAINED_EDGE_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/sqhoi/models/trained/edge)
  install(EXPORT sqhoiToolsTargets NAMESPACE sqhoi:: DESTINATION ${SQHOI_TOOLS_CMAKE_DIR})
  set(SQHOI_TOOLS_HOST_PROCESSOR ${CMAKE_HOST_SYSTEM_PROCESSOR})
  set(SQHOI_TOOLS_HOST_SYSTEM ${CMAKE_HOST_SYSTEM_NAME})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sqhoiToolsConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/sqhoiToolsConfig.cmake INSTALL_DESTINATION ${SQHOI_TOOLS_CMAKE_DIR}
    PATH_VARS SQHOI_TRAINED_EDGE_INSTALL_DIR)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/sqhoiToolsConfigVersion.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/sqhoiToolsConfigVersion.cmake @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sqhoiToolsConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/sqhoiToolsConfigVersion.cmake DESTINATION ${SQHOI_TOOLS_CMAKE_DIR})
endif()
