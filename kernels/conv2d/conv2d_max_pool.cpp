#include "kernels/conv2d/conv2d_max_pool.hpp"

#include <cstring>

#include "kernels/pool/pool.hpp"

namespace sqhoi::kernels {
namespace {

int64_t Max64(int64_t a, int64_t b) { return a > b ? a : b; }
int64_t Min64(int64_t a, int64_t b) { return a < b ? a : b; }

bool ValidStripes(const Shape& conv_output, const MaxPoolStripes& s) {
  if (conv_output.rank != 4 || s.stripe_rows < 1 || s.pool.filter_h < 1 || s.pool.stride_h < 1) return false;
  for (int i = 0; i < 4; ++i)
    if (conv_output[i] < 1) return false;
  return true;
}

// One extent of the conv output (ref::ValidateConv2d's formula); 0: none.
int64_t ConvExtent(int64_t in, int32_t pad_a, int32_t pad_b, int32_t kernel, int32_t stride) {
  const int64_t padded = in + pad_a + pad_b;
  return padded < kernel || stride < 1 ? 0 : (padded - kernel) / stride + 1;
}

Status Invalid(const char* what) { return Status::Error(StatusCode::kInvalidArgument, what); }

// The stripe loop for one conv call kind: `conv(context, params, input, output)`
// computes a Conv2d over the given views (plain or packed filter).
template <typename TIn, typename TOut, class ConvFn>
Status RunStripes(const KernelContext& context, const Conv2dParams& params, TensorView<const TIn> input,
                  const Shape& filter, const MaxPoolStripes& stripes, TensorView<TOut> output, ConvFn conv) {
  if (input.shape.rank != 4 || output.shape.rank != 4 || filter.rank != 4)
    return Invalid("conv2d_max_pool: input, filter and output must be rank 4");
  if (input.data == nullptr || output.data == nullptr) return Invalid("conv2d_max_pool: null input or output data");
  const ref::Padding& pad = params.padding;
  if (pad.top < 0 || pad.bottom < 0 || pad.top >= filter[1] || pad.bottom >= filter[1])
    return Invalid("conv2d_max_pool: conv top and bottom padding must be in [0, kernel height)");
  const int32_t batches = input.shape[0], in_h = input.shape[1], in_w = input.shape[2], in_c = input.shape[3];
  const int64_t conv_h = ConvExtent(in_h, pad.top, pad.bottom, filter[1], params.stride_h);
  const int64_t conv_w = ConvExtent(in_w, pad.left, pad.right, filter[2], params.stride_w);
  if (conv_h < 1 || conv_w < 1 || conv_h > INT32_MAX || conv_w > INT32_MAX)
    return Invalid("conv2d_max_pool: filter larger than the padded input, or a stride < 1");
  const Shape conv_shape = MakeShape(batches, static_cast<int32_t>(conv_h), static_cast<int32_t>(conv_w), filter[0]);
  if (stripes.stripe_rows < 1) return Invalid("conv2d_max_pool: stripe_rows must be >= 1");
  // The whole pool's shapes; the validation reads no data, so the output's
  // pointer stands in for the conv result that never exists.
  SQHOI_RETURN_IF_ERROR(ref::ValidateMaxPool2d(stripes.pool, TensorView<const TOut>{output.data, conv_shape}, output));
  const int64_t stripe_bytes = RoundUpScratch(Conv2dMaxPoolStripeBytes(conv_shape, ActivationTypeOf<TOut>(), stripes));
  SQHOI_RETURN_IF_ERROR(CheckScratch(context, stripe_bytes, "conv2d_max_pool: scratch smaller than the stripe's conv rows"));
  TOut* rows = static_cast<TOut*>(context.scratch);
  KernelContext inner = context;
  inner.scratch_bytes = context.scratch_bytes - stripe_bytes;
  inner.scratch = inner.scratch_bytes > 0 ? static_cast<uint8_t*>(context.scratch) + stripe_bytes : nullptr;

  const int32_t channels = filter[0], pool_h = output.shape[1], pool_w = output.shape[2];
  const int32_t kp = stripes.pool.filter_h, sp = stripes.pool.stride_h, pp = stripes.pool.padding.top;
  const int64_t row_elems = conv_w * channels;
  for (int32_t b = 0; b < batches; ++b) {
    const TIn* in_b = input.data + int64_t{b} * in_h * in_w * in_c;
    TOut* out_b = output.data + int64_t{b} * pool_h * pool_w * channels;
    int64_t have_lo = 0, have_hi = 0;  // conv rows [have_lo, have_hi) are in `rows`, from rows[0]
    for (int32_t c = 0; c < pool_h; c += stripes.stripe_rows) {
      const int32_t d = static_cast<int32_t>(Min64(int64_t{c} + stripes.stripe_rows, pool_h));
      // Pool rows [c, d) read conv rows [lo, hi); those outside the conv are padding.
      const int64_t lo = int64_t{c} * sp - pp, hi = int64_t{d - 1} * sp - pp + kp;
      const int64_t need_lo = Max64(lo, 0), need_hi = Min64(hi, conv_h);
      if (have_hi > need_lo) {  // rows the previous stripe's windows read too
        std::memmove(rows, rows + (need_lo - have_lo) * row_elems,
                     static_cast<size_t>((have_hi - need_lo) * row_elems) * sizeof(TOut));
      } else {
        have_hi = need_lo;
      }
      have_lo = need_lo;
      if (need_hi > have_hi) {
        // Conv rows [have_hi, need_hi) read input rows [top, end); outside the image: padding.
        const int64_t top = have_hi * params.stride_h - pad.top;
        const int64_t end = (need_hi - 1) * params.stride_h - pad.top + filter[1];
        const int64_t i0 = Max64(top, 0), i1 = Min64(end, in_h);
        Conv2dParams p = params;
        p.padding.top = static_cast<int32_t>(i0 - top);
        p.padding.bottom = static_cast<int32_t>(end - i1);
        const TensorView<const TIn> in{in_b + i0 * in_w * in_c,
                                       MakeShape(1, static_cast<int32_t>(i1 - i0), in_w, in_c)};
        const TensorView<TOut> out{rows + (have_hi - have_lo) * row_elems,
                                   MakeShape(1, static_cast<int32_t>(need_hi - have_hi), conv_shape[2], channels)};
        SQHOI_RETURN_IF_ERROR(conv(inner, p, in, out));
        have_hi = need_hi;
      }
      ref::MaxPool2dParams p = stripes.pool;
      p.padding.top = static_cast<int32_t>(need_lo - lo);
      p.padding.bottom = static_cast<int32_t>(hi - need_hi);
      const TensorView<const TOut> in{rows, MakeShape(1, static_cast<int32_t>(need_hi - need_lo), conv_shape[2], channels)};
      const TensorView<TOut> out{out_b + int64_t{c} * pool_w * channels, MakeShape(1, d - c, pool_w, channels)};
      SQHOI_RETURN_IF_ERROR(MaxPool2d(inner, p, in, out));
    }
  }
  return Status::Ok();
}

}  // namespace

Shape Conv2dMaxPoolStripeShape(const Shape& conv_output, const MaxPoolStripes& stripes) {
  if (!ValidStripes(conv_output, stripes)) return {};
  const int64_t rows = int64_t{stripes.stripe_rows - 1} * stripes.pool.stride_h + stripes.pool.filter_h;
  return MakeShape(1, static_cast<int32_t>(Min64(rows, conv_output[1])), conv_output[2], conv_output[3]);
}

int64_t Conv2dMaxPoolStripeBytes(const Shape& conv_output, ActivationType output, const MaxPoolStripes& stripes) {
  if (!ValidStripes(conv_output, stripes)) return 0;
  return Conv2dMaxPoolStripeShape(conv_output, stripes).elements() * static_cast<int64_t>(output);
}

#define SQHOI_CONV2D_MAX_POOL_DEFINE(TIn, TOut)                                                                     \
  Status Conv2dMaxPool(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                       TensorView<const TIn> input, TensorView<const int8_t> filter, TensorView<const int32_t> bias, \
                       const MaxPoolStripes& stripes, TensorView<TOut> output) {                                    \
    return RunStripes(context, params, input, filter.shape, stripes, output,                                        \
                      [&](const KernelContext& c, const Conv2dParams& p, TensorView<const TIn> in,                  \
                          TensorView<TOut> out) {                                                                   \
                        return Conv2d(c, p, quant, in, filter, bias, static_cast<const ref::Conv2dResidualT<TOut>*>(nullptr), \
                                      out);                                                                         \
                      });                                                                                           \
  }                                                                                                                 \
  Status Conv2dMaxPool(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                       TensorView<const TIn> input, const PackedConv2dFilter& filter, const MaxPoolStripes& stripes, \
                       TensorView<TOut> output) {                                                                   \
    return RunStripes(context, params, input, filter.filter.shape, stripes, output,                                 \
                      [&](const KernelContext& c, const Conv2dParams& p, TensorView<const TIn> in,                  \
                          TensorView<TOut> out) {                                                                   \
                        return Conv2dPacked(c, p, quant, in, filter,                                                \
                                            static_cast<const ref::Conv2dResidualT<TOut>*>(nullptr), out);          \
                      });                                                                                           \
  }
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_MAX_POOL_DEFINE)
#undef SQHOI_CONV2D_MAX_POOL_DEFINE

}  // namespace sqhoi::kernels
