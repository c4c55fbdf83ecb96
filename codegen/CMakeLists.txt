# Desktop side, one folder per pipeline stage (docs/codegen.md); a folder
# includes only the folders before it in this order:
#   io -> float_reference -> quantize -> plan -> lower -> emit -> sim -> cli
# Desktop code: may allocate and throw (errors name file, tensor and problem).
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)

function(sqhoi_codegen_library name)
  set(sources)
  foreach(dir ${ARGN})
    file(GLOB dir_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND sources ${dir_sources})
  endforeach()
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_compile_features(${name} PUBLIC cxx_std_20)
  sqhoi_desktop_target(${name})
endfunction()

# Loaders and writers: safetensors, config.json, checkpoints, package files.
sqhoi_codegen_library(sqhoi_codegen_io io)
target_link_libraries(sqhoi_codegen_io PUBLIC sqhoi_runtime nlohmann_json::nlohmann_json)

# The float reference: graph IR, its builder from a checkpoint, the executor
# and golden fixtures. The yardstick every tool links.
sqhoi_codegen_library(sqhoi_float_reference float_reference)
target_link_libraries(sqhoi_float_reference PUBLIC sqhoi_codegen_io sqhoi_float_kernels)
add_library(sqhoi::float_reference ALIAS sqhoi_float_reference)

# Quantization to a model package: calibration, lowering, memory plan, checks,
# emission and the quantized simulation.
sqhoi_codegen_library(sqhoi_codegen_lib quantize plan lower emit sim)
target_link_libraries(sqhoi_codegen_lib PUBLIC sqhoi_float_reference sqhoi_runtime sqhoi_kernels)
target_link_libraries(sqhoi_codegen_lib PRIVATE ${OpenCV_LIBS})
target_include_directories(sqhoi_codegen_lib SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_library(sqhoi::codegen_lib ALIAS sqhoi_codegen_lib)

# sqhoi-codegen: checkpoint + config + calibration clips -> model package.
find_package(CLI11 REQUIRED)
add_executable(sqhoi-codegen cli/sqhoi_codegen.cpp)
target_link_libraries(sqhoi-codegen PRIVATE sqhoi_codegen_lib CLI11::CLI11)
target_compile_definitions(sqhoi-codegen PRIVATE SQHOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SQHOI_VERSION="${PROJECT_VERSION}")
sqhoi_desktop_target(sqhoi-codegen)

add_executable(sqhoi-golden tools/golden_main.cpp)
target_link_libraries(sqhoi-golden PRIVATE sqhoi_float_reference sqhoi_hand_model CLI11::CLI11)
sqhoi_desktop_target(sqhoi-golden)
