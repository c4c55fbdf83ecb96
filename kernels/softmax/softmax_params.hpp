// Codegen-side derivation of SoftmaxParams from float quantization (desktop
// and device safe: float only, no double).
#pragma once

#include "kernels/quant.hpp"
#include "kernels/fixedpoint/fixed_point_math.hpp"
#include "kernels/softmax/softmax_ref.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

// input_scale: real value of one input unit (for Q*K^T accumulators
// s_q * s_k, with 1/sqrt(d_head) already folded into s_q); beta: softmax
// temperature (1 in the model). The multiplier beta * input_scale * 2^26 must
// be in [2^-32, 2^30) (one input unit worth at most 16 logits).
constexpr Status MakeSoftmaxParams(float input_scale, float beta, SoftmaxParams* out) {
  const float real = beta * input_scale * static_cast<float>(1 << kExpInputFracBits);
  if (!(real > 0.0f) || !(real < 1073741824.0f))
    return Status::Error(StatusCode::kInvalidArgument,
                         "softmax params: beta * input_scale must be in (0, 16)");
  const Requantizer r = QuantizeMultiplier(real);
  if (r.multiplier == 0)
    return Status::Error(StatusCode::kInvalidArgument,
                         "softmax params: beta * input_scale below 2^-58 flushes to zero");
  out->logit_scale = r;
  return Status::Ok();
}

}  // namespace sqhoi::ref
