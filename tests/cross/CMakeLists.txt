# Target checks of cross builds: the compiler targets what the toolchain file
# promises and the emulator executes it (aarch64: dot product under qemu-user).
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  sqhoi_add_test(test_aarch64_target SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_aarch64_target.cpp LABELS cross)
endif()

# No op of a shipped package on the scalar reference, on either aarch64 target
# (the coverage packages of models/CMakeLists.txt).
if(TARGET sqhoi_model_edge_trained_16x8_dotprod)
  sqhoi_add_test(test_neon_coverage SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_neon_coverage.cpp
    LIBS sqhoi_model_edge sqhoi_model_edge_dotprod sqhoi_model_edge_trained_16x8 sqhoi_model_edge_trained_16x8_dotprod
    LABELS cross)
endif()
