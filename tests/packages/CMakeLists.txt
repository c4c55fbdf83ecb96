# The built model packages: each emitted plan passes the dataflow replay and
# its constants agree with the plan; sqhoi-codegen twice gives identical files.
set(config_edge ${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json)
set(config_paper ${PROJECT_BINARY_DIR}/models/paper_checkpoint/config.json)
set(config_edge_trained_16x8 ${PROJECT_SOURCE_DIR}/models/trained/edge/config.json)
foreach(model edge paper edge_trained_16x8)
  if(TARGET sqhoi_model_${model})
    set(test test_package_${model})
    sqhoi_add_test(${test} SOURCES test_package.cpp LIBS sqhoi_model_${model} sqhoi_codegen_lib LABELS codegen)
    target_compile_definitions(${test} PRIVATE SQHOI_PACKAGE_HEADER="${model}_model.hpp"
                               SQHOI_PACKAGE_NS=sqhoi_models::${model} SQHOI_PACKAGE_SUITE=Package_${model}
                               SQHOI_PACKAGE_CONFIG="${config_${model}}")
  endif()
endforeach()

add_test(NAME codegen.twice_is_byte_identical
  COMMAND ${CMAKE_COMMAND} -DCODEGEN=$<TARGET_FILE:sqhoi-codegen>
          -DCHECKPOINT=${PROJECT_SOURCE_DIR}/tests/fixtures/edge/model.safetensors
          -DCONFIG=${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/twice -P ${CMAKE_CURRENT_SOURCE_DIR}/codegen_twice.cmake)
set_tests_properties(codegen.twice_is_byte_identical PROPERTIES LABELS codegen TIMEOUT 300)

add_test(NAME codegen.targets_name_themselves_and_pack_in_place
  COMMAND ${CMAKE_COMMAND} -DCODEGEN=$<TARGET_FILE:sqhoi-codegen>
          -DCHECKPOINT=${PROJECT_SOURCE_DIR}/tests/fixtures/edge/model.safetensors
          -DCONFIG=${PROJECT_SOURCE_DIR}/tests/fixtures/edge/config.json
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/targets -P ${CMAKE_CURRENT_SOURCE_DIR}/codegen_targets.cmake)
set_tests_properties(codegen.targets_name_themselves_and_pack_in_place PROPERTIES LABELS codegen TIMEOUT 300)

add_test(NAME codegen.rejects_bad_input
  COMMAND ${CMAKE_COMMAND} -DCODEGEN=$<TARGET_FILE:sqhoi-codegen> -DSOURCE=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad -P ${CMAKE_CURRENT_SOURCE_DIR}/codegen_bad_input.cmake)
set_tests_properties(codegen.rejects_bad_input PROPERTIES LABELS codegen TIMEOUT 120)
