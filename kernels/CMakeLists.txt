# sqhoi_kernels: int8 fixed-point kernels (ref/ is the scalar contract;
# x86/ and neon/ are bit-exact SIMD variants picked by dispatch.cpp).
# Freestanding: no heap, no exceptions, no RTTI, no double.
file(GLOB SQHOI_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ref/*.cpp)
add_library(sqhoi_kernels STATIC ${SQHOI_KERNEL_SOURCES} dispatch.cpp)

# SIMD variants: per-file ISA flags, so the library still runs on CPUs
# without them (dispatch.cpp calls a variant only after detecting it).
# -Wno-maybe-uninitialized: GCC 12 false positive inside its own
# _mm*_undefined_* intrinsics.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(sqhoi_kernels PRIVATE x86/conv_avx2.cpp x86/conv_avx512vnni.cpp x86/conv_avx512vnni_packed.cpp x86/matmul_avx512.cpp x86/softmax_avx512.cpp x86/layernorm_avx512.cpp x86/add_avx512.cpp)
  set_source_files_properties(x86/conv_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-Wno-maybe-uninitialized")
  set_source_files_properties(x86/conv_avx512vnni.cpp x86/conv_avx512vnni_packed.cpp x86/matmul_avx512.cpp x86/softmax_avx512.cpp x86/layernorm_avx512.cpp x86/add_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq;-mavx512vnni;-Wno-maybe-uninitialized")
  target_compile_definitions(sqhoi_kernels PRIVATE SQHOI_X86_KERNELS=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_sources(sqhoi_kernels PRIVATE neon/conv_neon_dot.cpp)
  set_source_files_properties(neon/conv_neon_dot.cpp PROPERTIES COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
  target_compile_definitions(sqhoi_kernels PRIVATE SQHOI_NEON_KERNELS=1)
endif()

target_include_directories(sqhoi_kernels PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/sqhoi>)
target_compile_features(sqhoi_kernels PUBLIC cxx_std_20)
sqhoi_freestanding_target(sqhoi_kernels)
add_library(sqhoi::kernels ALIAS sqhoi_kernels)

# Float reference kernels: desktop only (Eigen).
if(SQHOI_DESKTOP)
  add_subdirectory(float)
endif()
