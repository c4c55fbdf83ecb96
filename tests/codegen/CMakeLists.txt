# One test executable per tests/codegen/test_*.cpp (loaders, graph, float executor, golden).
file(GLOB SQHOI_CODEGEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM SQHOI_CODEGEN_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_golden_paper.cpp)
foreach(src ${SQHOI_CODEGEN_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sqhoi_add_test(${name} SOURCES ${src} LIBS sqhoi_codegen_lib sqhoi_hand_model LABELS codegen)
  target_compile_definitions(${name} PRIVATE SQHOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The paper golden test needs the CI-built paper checkpoint (tests/python, ctest fixture
# sqhoi_paper_checkpoint, written to <build>/paper_model); one ctest entry so it can require it.
add_executable(test_golden_paper test_golden_paper.cpp)
target_link_libraries(test_golden_paper PRIVATE sqhoi_codegen_lib sqhoi_hand_model GTest::gtest_main)
target_compile_definitions(test_golden_paper PRIVATE SQHOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SQHOI_PAPER_CHECKPOINT_DIR="${CMAKE_BINARY_DIR}/paper_model")
add_test(NAME PaperGolden.TemporalCasesAndBackboneFramesMatchPyTorch COMMAND test_golden_paper)
set_tests_properties(PaperGolden.TemporalCasesAndBackboneFramesMatchPyTorch PROPERTIES
                     LABELS "codegen;golden" FIXTURES_REQUIRED sqhoi_paper_checkpoint TIMEOUT 300)

# The calibration test writes a small video with OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core videoio)
target_link_libraries(test_calibration PRIVATE ${OpenCV_LIBS})
target_include_directories(test_calibration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The op schema round trip: schema_rows_gen prints one row of every schema type
# as codegen emits it, and test_op_schema compiles that text back.
add_executable(schema_rows_gen schema_rows_gen.cpp)
target_link_libraries(schema_rows_gen PRIVATE sqhoi_codegen_lib)
set(SQHOI_SCHEMA_ROWS ${CMAKE_CURRENT_BINARY_DIR}/schema_rows/schema_rows_emitted.hpp)
add_custom_command(OUTPUT ${SQHOI_SCHEMA_ROWS}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/schema_rows
                   COMMAND schema_rows_gen ${SQHOI_SCHEMA_ROWS}
                   DEPENDS schema_rows_gen
                   COMMENT "schema_rows_gen: one emitted row per schema type")
target_sources(test_op_schema PRIVATE ${SQHOI_SCHEMA_ROWS})
target_include_directories(test_op_schema PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/schema_rows)
