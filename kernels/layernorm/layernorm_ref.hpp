// Integer LayerNorm over token rows of d channels.
// Input int8 or int16 (any zero point; it cancels). Integer sums give
// t_i = d*q_i - sum(q) and V = d*sum(q^2) - sum(q)^2 + eps_term (= d^2 times
// the variance plus eps, in input units); n_i = t_i / sqrt(V) is formed in
// Q6.25 with the integer inverse square root; per-channel gamma/s_out and
// beta/s_out + zp_out (folded by layernorm_params.hpp) give the int8 or int16
// output. Numerics and bounds: docs/numerics.md (Softmax and LayerNorm).
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

inline constexpr int32_t kLayerNormMaxChannels = 4096;  // keeps |n| < 64, n in Q6.25
inline constexpr int kLayerNormNormFracBits = 25;       // n_i in Q6.25
inline constexpr int kLayerNormOutFracBits = 8;         // output accumulated at 1/256 LSB

struct LayerNormParams {
  int32_t channels = 0;  // d
  // round(d^2 * eps / input_scale^2), added to V; >= 0.
  int64_t eps_term = 0;
  // [d] per channel: n (Q6.25) -> output LSB * 2^8; real gamma_c / s_out * 2^-17.
  // The multiplier carries gamma's sign (it may be negative).
  const Requantizer* channel_scale = nullptr;
  // [d] per channel: round((beta_c / s_out + zp_out) * 2^8).
  const int32_t* channel_bias = nullptr;
};

struct LayerNormDims {
  int32_t rows = 0;      // tokens
  int32_t channels = 0;  // d; input and output are [rows][channels], contiguous
};

// Every check of LayerNorm without computing (shared with kernels/kernels.hpp).
Status ValidateLayerNorm(const LayerNormParams& params, const LayerNormDims& dims, const void* input,
                         const void* output);

// The (input, output) element types every LayerNorm overload comes in: int8
// or int16 each way. The reference and the dispatch (layernorm.hpp) stamp
// their overloads from it.
#define SQHOI_LAYERNORM_TYPES(X) X(int8_t, int8_t) X(int16_t, int8_t) X(int8_t, int16_t) X(int16_t, int16_t)

#define SQHOI_LAYERNORM_REF_DECLARE(In, Out) \
  Status LayerNorm(const LayerNormParams& params, const LayerNormDims& dims, const In* input, Out* output);
SQHOI_LAYERNORM_TYPES(SQHOI_LAYERNORM_REF_DECLARE)
#undef SQHOI_LAYERNORM_REF_DECLARE

}  // namespace sqhoi::ref
