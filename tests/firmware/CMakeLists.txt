# The firmware example's workloads on the host and under qemu-user: their
# checksums must equal the committed goldens that the Cortex-M firmware checks.
sqhoi_add_test(test_firmware_pipeline
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_firmware_pipeline.cpp
  LIBS sqhoi_firmware_pipeline
  LABELS firmware)

if(TARGET sqhoi_model_edge)
  sqhoi_add_test(test_firmware_model
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_firmware_model.cpp
    LIBS sqhoi_firmware_model_workload sqhoi_model_edge
    LABELS firmware)
endif()

# cross/consumer's program on this build's edge_trained_16x8 package (the same
# bytes the consumer generates from the installed tools): its checksum must
# equal cross/consumer/golden.txt, which the consumer checks on x86, aarch64
# and the Cortex-M55 (docs/cross.md). When the golden changes, copy the value
# this test prints.
if(TARGET sqhoi_model_edge_trained_16x8)
  set(consumer_dir ${PROJECT_SOURCE_DIR}/cross/consumer)
  file(STRINGS ${consumer_dir}/golden.txt consumer_golden REGEX "^0x[0-9a-f]+$")
  add_executable(test_consumer_program ${consumer_dir}/main.cpp ${consumer_dir}/clip.S
                 ${PROJECT_SOURCE_DIR}/cross/board/hosted.c)
  set_source_files_properties(${consumer_dir}/clip.S PROPERTIES COMPILE_OPTIONS "-Wa,-I${consumer_dir}/clip"
                              OBJECT_DEPENDS ${consumer_dir}/clip/clip.rgb)
  target_include_directories(test_consumer_program PRIVATE ${PROJECT_SOURCE_DIR}/cross/board ${consumer_dir}/clip)
  target_link_libraries(test_consumer_program PRIVATE sqhoi_model_edge_trained_16x8 sqhoi::runtime)
  target_compile_definitions(test_consumer_program PRIVATE SQHOI_CONSUMER_GOLDEN=${consumer_golden}u)
  sqhoi_freestanding_target(test_consumer_program)
  add_test(NAME consumer_program_matches_golden COMMAND test_consumer_program)
  set_tests_properties(consumer_program_matches_golden PROPERTIES LABELS firmware
                       PASS_REGULAR_EXPRESSION "checksum ok")
endif()
