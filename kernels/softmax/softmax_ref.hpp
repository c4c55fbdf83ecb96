// Integer softmax over rows of attention scores with a key mask.
// Input: int8 or int16 requantized scores (any zero point) or raw int32 Q*K^T
// accumulators; only the scale matters (softmax is shift-invariant). Output: probabilities as int16
// at scale 1/32768 (zero point 0, the model's choice) or uint8 at 1/256
// (zero point 0), both clamped to the type's maximum.
// Numerics and error bound: docs/numerics.md (Softmax and LayerNorm).
#pragma once

#include <cstdint>
#include <limits>

#include "kernels/quant.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

inline constexpr int32_t kSoftmaxMaxKeys = 1 << 16;
inline constexpr int32_t kSoftmaxAllKeys = std::numeric_limits<int32_t>::max();
inline constexpr int kSoftmaxS16OutputFracBits = 15;  // int16 output scale 1/32768
inline constexpr int kSoftmaxU8OutputFracBits = 8;    // uint8 output scale 1/256

struct SoftmaxParams {
  // Integer score difference (x - row max, input units) -> logit difference
  // in Q5.26: real multiplier beta * input_scale * 2^26 (see softmax_params.hpp).
  Requantizer logit_scale;
};

// Which keys a query row sees; the three rules combine with AND. Masked keys
// contribute exactly nothing (their score is never read); a row that sees no
// key is all zeros.
struct SoftmaxMask {
  const uint8_t* key_present = nullptr;  // [keys], nonzero = present; null = all present
  int32_t valid_keys = kSoftmaxAllKeys;  // keys >= valid_keys are masked (padding)
  int32_t window = 0;                    // > 0: query q sees only keys [q*window, (q+1)*window)
};

// Input and output are [batches][queries][keys], row-major and contiguous.
// batches is typically the head count; the window rule uses the query index.
struct SoftmaxDims {
  int32_t batches = 1;
  int32_t queries = 0;
  int32_t keys = 0;
};

// Every check of Softmax without computing (shared with kernels/kernels.hpp).
Status ValidateSoftmax(const SoftmaxParams& params, const SoftmaxMask& mask, const SoftmaxDims& dims,
                       const void* input, const void* output);

// The (input, output) element types every Softmax overload comes in: int8,
// int16 or int32 scores to int16 or uint8 probabilities. The reference and
// the dispatch (softmax.hpp) stamp their overloads from it.
#define SQHOI_SOFTMAX_TYPES(X) \
  X(int8_t, int16_t) X(int16_t, int16_t) X(int32_t, int16_t) X(int8_t, uint8_t) X(int16_t, uint8_t) X(int32_t, uint8_t)

#define SQHOI_SOFTMAX_REF_DECLARE(In, Out)                                                       \
  Status Softmax(const SoftmaxParams& params, const SoftmaxMask& mask, const SoftmaxDims& dims, \
                 const In* input, Out* output);
SQHOI_SOFTMAX_TYPES(SQHOI_SOFTMAX_REF_DECLARE)
#undef SQHOI_SOFTMAX_REF_DECLARE

}  // namespace sqhoi::ref
