# One test executable per tests/kernels/test_*.cpp, linked against the kernels.
file(GLOB SQHOI_KERNEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SQHOI_KERNEL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sqhoi_add_test(${name} SOURCES ${src} LIBS sqhoi_kernels LABELS kernels)
endforeach()

# No kernel function keeps more than 1 KiB on its stack (scratch lives in the
# KernelContext, sized by the *ScratchBytes twins): the -fstack-usage files
# of every sqhoi_kernels object, checked on the host for this build's target.
add_test(NAME kernel_stack_usage COMMAND ${CMAKE_COMMAND}
  -DSU_DIR=${PROJECT_BINARY_DIR}/kernels/CMakeFiles/sqhoi_kernels.dir -DLIMIT=1024
  -P ${PROJECT_SOURCE_DIR}/cmake/check_stack_usage.cmake)
set_tests_properties(kernel_stack_usage PROPERTIES LABELS kernels)
