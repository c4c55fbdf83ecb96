// A convolution whose result only a max pool reads, streamed in row stripes:
// the conv computes a few of its output rows into the scratch, the pool
// reduces them to `stripe_rows` rows of the final output, and the next stripe
// reuses the rows both windows share. The conv's whole output never exists:
// the paper stem's 128x128x64 conv1 result (1 MiB) becomes 3 rows (24 KiB).
//
// Bit-identical to Conv2d (or Conv2dPacked) followed by MaxPool2d on every
// variant: each stripe is a Conv2d over the input rows its output rows read
// (the stripe's own top / bottom padding where it meets the image border) and
// a MaxPool2d over the conv rows its windows read (likewise), and both are
// exact per output element. No fused residual.
//
// Scratch (the context's): the stripe's conv rows first
// (Conv2dMaxPoolStripeBytes, rounded up to 64), then the conv's scratch for one
// stripe (Conv2dScratchBytes / Conv2dPackedScratchBytes over the
// Conv2dMaxPoolStripeShape output, per task) and the pool's, which share it.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/conv2d/conv2d.hpp"
#include "kernels/pool/pool_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::kernels {

// The pool and how many of its output rows one stripe writes (>= 1).
struct MaxPoolStripes {
  ref::MaxPool2dParams pool;
  int32_t stripe_rows = 1;
};

// The conv output of one stripe, NHWC [1, rows, W, C] with rows =
// (stripe_rows - 1) * stride_h + filter_h capped at the conv's height:
// what the conv's scratch is sized over. `conv_output` is the whole conv's.
Shape Conv2dMaxPoolStripeShape(const Shape& conv_output, const MaxPoolStripes& stripes);

// Bytes of one stripe's conv rows (Conv2dMaxPoolStripeShape elements x the
// conv output's element size); 0 for an invalid shape or stripe count.
int64_t Conv2dMaxPoolStripeBytes(const Shape& conv_output, ActivationType output, const MaxPoolStripes& stripes);

// `output` is the pooled result, NHWC; the conv's output shape follows from
// `input`, the filter and `params`. The conv's `params.activation` clamps its
// result; `stripes.pool.activation` the pool's.
#define SQHOI_CONV2D_MAX_POOL_DECLARE(TIn, TOut)                                                                    \
  Status Conv2dMaxPool(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                       TensorView<const TIn> input, TensorView<const int8_t> filter, TensorView<const int32_t> bias, \
                       const MaxPoolStripes& stripes, TensorView<TOut> output);                                     \
  Status Conv2dMaxPool(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                       TensorView<const TIn> input, const PackedConv2dFilter& filter, const MaxPoolStripes& stripes, \
                       TensorView<TOut> output);
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_MAX_POOL_DECLARE)
#undef SQHOI_CONV2D_MAX_POOL_DECLARE

}  // namespace sqhoi::kernels
