# ctest: run a firmware ELF on qemu-system-arm's MPS3 AN547 (Cortex-M55) with
# semihosting. EXPECT=pass: exit 0 and "checksum ok"; EXPECT=mismatch: a
# non-zero exit and "checksum MISMATCH" (proves a wrong result is caught).
# cmake -DQEMU=<qemu-system-arm> -DELF=<file> -DEXPECT=pass|mismatch -P run_on_qemu.cmake
cmake_minimum_required(VERSION 3.25)
execute_process(
  COMMAND ${QEMU} -M mps3-an547 -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native -kernel ${ELF}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 100)
set(out "${out}${err}")  # semihosting writes to stderr
message("${out}")
if(EXPECT STREQUAL "pass")
  if(NOT rc EQUAL 0 OR NOT out MATCHES "checksum ok")
    message(FATAL_ERROR "firmware run failed (exit ${rc})")
  endif()
elseif(EXPECT STREQUAL "mismatch")
  if(rc EQUAL 0 OR NOT out MATCHES "checksum MISMATCH")
    message(FATAL_ERROR "a wrong golden was not reported (exit ${rc})")
  endif()
else()
  message(FATAL_ERROR "EXPECT must be pass or mismatch, got '${EXPECT}'")
endif()
message(STATUS "firmware run as expected (${EXPECT}, exit ${rc})")
