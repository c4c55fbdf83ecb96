# sqhoi_kernels: int8/int16 fixed-point kernels, one folder per op
# (conv2d/, fully_connected/, matmul/, softmax/, layernorm/, elementwise/,
# pool/). In each: <op>_ref.* is the scalar contract, <op>.* the entry points
# (KernelContext first, a *ScratchBytes twin), <op>_<types>_<isa>.cpp the
# bit-exact SIMD variants. variant.cpp picks the ISA; fixedpoint/ holds the
# primitives (scalar, AVX-512, AVX2, NEON, Helium) under one name each.
# Freestanding: no heap, no exceptions, no RTTI, no double.
set(SQHOI_KERNEL_OPS conv2d fully_connected matmul softmax layernorm elementwise pool)
set(SQHOI_KERNEL_SOURCES variant.cpp)
foreach(op ${SQHOI_KERNEL_OPS})
  file(GLOB op_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${op}/*_ref.cpp)
  list(APPEND SQHOI_KERNEL_SOURCES ${op_sources})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${op}/${op}.cpp)
    list(APPEND SQHOI_KERNEL_SOURCES ${op}/${op}.cpp)
  endif()
endforeach()
list(APPEND SQHOI_KERNEL_SOURCES elementwise/add.cpp conv2d/conv2d_max_pool.cpp)
add_library(sqhoi_kernels STATIC ${SQHOI_KERNEL_SOURCES})

# SIMD variants: per-file ISA flags, so the library still runs on CPUs
# without them (an entry point calls a variant only after variant.cpp has
# detected it). -Wno-(maybe-)uninitialized: GCC 12 false positives inside its
# own _mm*_undefined_* intrinsics (the masked forms' "undefined" source).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(avx2_sources conv2d/conv2d_s8_avx2.cpp conv2d/conv2d_s16_avx2.cpp)
  set(avx512_sources conv2d/conv2d_s8_avx512vnni.cpp conv2d/conv2d_s16_avx512vnni.cpp
    conv2d/conv2d_s8_avx512vnni_packed.cpp matmul/matmul_s8_s16_avx512.cpp softmax/softmax_s32_avx512.cpp
    layernorm/layernorm_avx512.cpp elementwise/add_s8_avx512.cpp)
  target_sources(sqhoi_kernels PRIVATE ${avx2_sources} ${avx512_sources})
  set_source_files_properties(${avx2_sources} PROPERTIES COMPILE_OPTIONS "-mavx2;-Wno-maybe-uninitialized;-Wno-uninitialized")
  set_source_files_properties(${avx512_sources} PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq;-mavx512vnni;-Wno-maybe-uninitialized;-Wno-uninitialized")
  target_compile_definitions(sqhoi_kernels PRIVATE SQHOI_X86_KERNELS=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(neon_sources conv2d/conv2d_s8_neondot.cpp conv2d/conv2d_s8_neondot_packed.cpp conv2d/conv2d_s16_neon.cpp matmul/matmul_s8_s16_neon.cpp
    softmax/softmax_s32_neon.cpp layernorm/layernorm_neon.cpp elementwise/add_s8_s16_neon.cpp
    elementwise/elementwise_s8_s16_neon.cpp pool/pool_s8_s16_neon.cpp)
  target_sources(sqhoi_kernels PRIVATE ${neon_sources})
  set_source_files_properties(${neon_sources} PROPERTIES COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
  target_compile_definitions(sqhoi_kernels PRIVATE SQHOI_NEON_KERNELS=1)
else()
  # Helium (MVE integer): part of the core's -mcpu (cortex-m55 with a
  # hard-float ABI sets __ARM_FEATURE_MVE), so no per-file flags.
  include(CheckCXXSourceCompiles)
  check_cxx_source_compiles("#include <arm_mve.h>
#if !defined(__ARM_FEATURE_MVE) || !(__ARM_FEATURE_MVE & 1)
#error no MVE integer
#endif
int main() { return 0; }" SQHOI_HAVE_MVE)
  if(SQHOI_HAVE_MVE)
    target_sources(sqhoi_kernels PRIVATE conv2d/conv2d_s8_helium.cpp conv2d/conv2d_s16_helium.cpp
      matmul/matmul_helium.cpp elementwise/add_s8_helium.cpp pool/pool_helium.cpp
      layernorm/layernorm_helium.cpp softmax/softmax_helium.cpp)
    target_compile_definitions(sqhoi_kernels PRIVATE SQHOI_HELIUM_KERNELS=1)
  endif()
endif()

# Stack proof: every kernel function's frame (GCC/Clang -fstack-usage writes
# a .su file beside each object) is checked by the kernel_stack_usage test
# (tests/kernels/CMakeLists.txt): at most 1 KiB, never unbounded.
target_compile_options(sqhoi_kernels PRIVATE -fstack-usage)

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
