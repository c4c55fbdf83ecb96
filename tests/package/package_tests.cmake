# The installed package as a user meets it (docs/cross.md), as ctests of this
# build: sqhoi_add_package_tests() registers, for a host build, the install with
# its host tools and the memory budget of sqhoi_add_model; for a cross build,
# the rejection of this architecture's install by a host project, and (bare
# metal) the error without host tools and cross/consumer via add_subdirectory.
# The consumer from the install tree on every target: scripts/test.sh's docs stage.
set(SQHOI_PACKAGE_TESTS_DIR ${CMAKE_CURRENT_LIST_DIR})

function(sqhoi_add_package_tests)
  set(driver ${CMAKE_COMMAND} -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
  set(work ${PROJECT_BINARY_DIR}/_package_tests)
  set(prefix ${work}/prefix)
  set(install -DINSTALL_FROM=${PROJECT_BINARY_DIR} -DPREFIX=${prefix})

  if(NOT CMAKE_CROSSCOMPILING)
    # The host install: libraries, headers, sqhoiConfig with sqhoi_add_model, and
    # sqhoiTools (sqhoi-codegen, sqhoi-synth) found beside it by find_package(sqhoi).
    add_test(NAME package_install_finds_host_tools
      COMMAND ${CMAKE_COMMAND} ${install} -DSOURCE=${SQHOI_PACKAGE_TESTS_DIR}/probe -DBUILD=${work}/probe
              -DARGS=-Dsqhoi_DIR=${prefix}/lib/cmake/sqhoi -DEXPECT=pass -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
    set_tests_properties(package_install_finds_host_tools PROPERTIES FIXTURES_SETUP sqhoi_host_install
      PASS_REGULAR_EXPRESSION "sqhoi: host tools \\(sqhoiTools\\) found: .*/bin/sqhoi-codegen" LABELS package)
    # Over budget: the build fails naming both numbers of both budgets.
    add_test(NAME package_budget_fails_the_build
      COMMAND ${CMAKE_COMMAND} -DSOURCE=${SQHOI_PACKAGE_TESTS_DIR}/budget -DBUILD=${work}/budget
              "-DARGS=-Dsqhoi_DIR=${prefix}/lib/cmake/sqhoi|-DFIXTURE_DIR=${PROJECT_SOURCE_DIR}/tests/fixtures/edge|-DMAX_ARENA=1000|-DMAX_FLASH=1000"
              -DEXPECT=build_error
              "-DREGEX=flash [0-9]+ bytes \\(weights [0-9]+ \\+ plan [0-9]+\\) exceeds MAX_FLASH_BYTES 1000.*arena [0-9]+ bytes exceeds MAX_ARENA_BYTES 1000"
              -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
    set_tests_properties(package_budget_fails_the_build PROPERTIES FIXTURES_REQUIRED sqhoi_host_install
      TIMEOUT 300 LABELS package)
    # Within budget, with sqhoi_add_bench: the project's own sqhoi-bench times its package.
    add_test(NAME package_bench_for_a_user_package
      COMMAND ${CMAKE_COMMAND} -DSOURCE=${SQHOI_PACKAGE_TESTS_DIR}/budget -DBUILD=${work}/bench
              "-DARGS=-Dsqhoi_DIR=${prefix}/lib/cmake/sqhoi|-DFIXTURE_DIR=${PROJECT_SOURCE_DIR}/tests/fixtures/edge|-DMAX_ARENA=1000000|-DMAX_FLASH=100000000|-DBENCH=ON|-DCMAKE_BUILD_TYPE=Release"
              -DEXPECT=pass -DRUN_TESTS=ON -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
    set_tests_properties(package_bench_for_a_user_package PROPERTIES FIXTURES_REQUIRED sqhoi_host_install
      TIMEOUT 300 LABELS package)
    return()
  endif()

  # A host project (no toolchain file) offered this cross build's install: rejected
  # at configure time, naming both architectures.
  add_test(NAME package_rejects_wrong_architecture
    COMMAND ${CMAKE_COMMAND} ${install} -DSOURCE=${SQHOI_PACKAGE_TESTS_DIR}/probe -DBUILD=${work}/wrong_arch
            -DARGS=-Dsqhoi_DIR=${prefix}/lib/cmake/sqhoi -DEXPECT=configure_error
            "-DREGEX=version: ${PROJECT_VERSION} built for ${CMAKE_SYSTEM_NAME}/${CMAKE_SYSTEM_PROCESSOR}, not for this project's ${CMAKE_HOST_SYSTEM_NAME}/${CMAKE_HOST_SYSTEM_PROCESSOR}"
            -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
  set_tests_properties(package_rejects_wrong_architecture PROPERTIES FIXTURES_SETUP sqhoi_cross_install LABELS package)

  if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
    # cross/consumer for this target with the install but no host tools: a clear error.
    # (CMake wraps the message at spaces wherever the paths end: the regex spans words only.)
    add_test(NAME package_without_host_tools_says_so
      COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}/cross/consumer -DBUILD=${work}/no_tools
              "-DARGS=-DCMAKE_TOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE}|-Dsqhoi_DIR=${prefix}/lib/cmake/sqhoi|-DSQHOI_TRAINED_EDGE_DIR=${PROJECT_SOURCE_DIR}/models/trained/edge"
              -DEXPECT=configure_error
              "-DREGEX=sqhoi-(codegen|synth)\\..*runs.*build.*host.*-DsqhoiTools_DIR=<host"
              -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
    set_tests_properties(package_without_host_tools_says_so PROPERTIES FIXTURES_REQUIRED sqhoi_cross_install
      LABELS package)
    # cross/consumer with add_subdirectory(sqhoi) and the given host tools: builds
    # edge_trained_16x8 for this target, runs it (qemu) against the golden.
    if(SQHOI_CODEGEN_EXECUTABLE AND SQHOI_SYNTH_EXECUTABLE AND EXISTS "${SQHOI_CODEGEN_EXECUTABLE}"
       AND EXISTS "${SQHOI_SYNTH_EXECUTABLE}")
      add_test(NAME firmware_consumer_via_subdirectory
        COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}/cross/consumer -DBUILD=${work}/subdirectory
                "-DARGS=-DCMAKE_TOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE}|-DCMAKE_BUILD_TYPE=Release|-DSQHOI_SOURCE_DIR=${PROJECT_SOURCE_DIR}|-DSQHOI_CODEGEN_EXECUTABLE=${SQHOI_CODEGEN_EXECUTABLE}|-DSQHOI_SYNTH_EXECUTABLE=${SQHOI_SYNTH_EXECUTABLE}"
                -DEXPECT=pass -DRUN_TESTS=ON -P ${SQHOI_PACKAGE_TESTS_DIR}/run_project.cmake)
      set_tests_properties(firmware_consumer_via_subdirectory PROPERTIES TIMEOUT 900 LABELS "package;firmware")
    else()
      message(STATUS "sqhoi: no host sqhoi-codegen and sqhoi-synth (SQHOI_CODEGEN_EXECUTABLE, SQHOI_SYNTH_EXECUTABLE): "
                     "firmware_consumer_via_subdirectory is not run")
    endif()
  endif()
endfunction()
