// AVX2 int16-input (16x8) convolution (vpmaddwd over int16 windows), bit-exact with
// ref::Conv2d; the ISA policy is conv2d_avx2.hpp. Compiled with -mavx2;
// reached only when cpuid reports AVX2 (kernels/variant.cpp).
#include "kernels/conv2d/conv2d_avx2.hpp"
#include "kernels/conv2d/conv2d_driver.hpp"

namespace sqhoi::simd {

void Conv2dS16Avx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<Avx2, int16_t>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
