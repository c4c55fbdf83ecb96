#include "cross/firmware/pipeline.hpp"

#include <array>

#include "cross/firmware/test_data.hpp"
#include "kernels/quant.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "kernels/pool/pool_ref.hpp"

namespace sqhoi::firmware {
namespace {

// Quantization of the pipeline (float only here, folded at compile time).
constexpr float kInputScale = 1.0f / 255.0f;
constexpr int32_t kInputZeroPoint = -128;
constexpr float kConvOutScale = 0.02f;
constexpr int32_t kConvOutZeroPoint = -128;  // ReLU output: real 0 maps to -128
constexpr float kLogitScale = 0.015f;
constexpr int32_t kLogitZeroPoint = 0;

// Symmetric per-channel weight scales, spread so channels differ.
constexpr float ConvWeightScale(int oc) { return (0.25f + 0.05f * static_cast<float>(oc)) / 127.0f; }
constexpr float FcWeightScale(int k) { return (0.02f + 0.002f * static_cast<float>(k)) / 127.0f; }

constexpr std::array<Requantizer, kConvOutC> MakeConvRequant() {
  std::array<Requantizer, kConvOutC> r{};
  for (int oc = 0; oc < kConvOutC; ++oc)
    r[static_cast<size_t>(oc)] = QuantizeMultiplier(kInputScale * ConvWeightScale(oc) / kConvOutScale);
  return r;
}
constexpr std::array<Requantizer, kClasses> MakeFcRequant() {
  std::array<Requantizer, kClasses> r{};
  for (int k = 0; k < kClasses; ++k)
    r[static_cast<size_t>(k)] = QuantizeMultiplier(kConvOutScale * FcWeightScale(k) / kLogitScale);
  return r;
}
constexpr std::array<Requantizer, kConvOutC> kConvRequant = MakeConvRequant();
constexpr std::array<Requantizer, kClasses> kFcRequant = MakeFcRequant();

}  // namespace

Status RunPipelineFrame(const int8_t* frame, uint8_t* arena, size_t arena_bytes, int8_t* logits) {
  if (frame == nullptr || logits == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "firmware pipeline: null frame or logits pointer");
  if (arena == nullptr || arena_bytes < kPipelineArenaBytes)
    return Status::Error(StatusCode::kBufferTooSmall, "firmware pipeline: arena bytes",
                         static_cast<int64_t>(kPipelineArenaBytes),
                         arena == nullptr ? 0 : static_cast<int64_t>(arena_bytes));
  int8_t* conv = reinterpret_cast<int8_t*>(arena + kConvOffset);
  int8_t* pool = reinterpret_cast<int8_t*>(arena + kPoolOffset);

  // conv 3x3, same padding (padded pixels = input zero point), fused ReLU.
  ref::Conv2dParams conv_params;
  conv_params.padding = {1, 1, 1, 1};
  conv_params.activation = {kConvOutZeroPoint, 127};
  ref::Conv2dQuant conv_quant;
  conv_quant.input_zero_point = kInputZeroPoint;
  conv_quant.output_zero_point = kConvOutZeroPoint;
  conv_quant.output_requant = kConvRequant.data();
  SQHOI_RETURN_IF_ERROR(ref::Conv2d(conv_params, conv_quant, {frame, MakeShape(1, kInH, kInW, kInC)},
                                    {kConvWeights.data(), MakeShape(kConvOutC, kKernel, kKernel, kInC)},
                                    {kConvBias.data(), MakeShape(kConvOutC)}, nullptr,
                                    {conv, MakeShape(1, kInH, kInW, kConvOutC)}));

  ref::MaxPool2dParams pool_params;
  pool_params.filter_h = pool_params.filter_w = 2;
  pool_params.stride_h = pool_params.stride_w = 2;
  SQHOI_RETURN_IF_ERROR(ref::MaxPool2d(pool_params, {conv, MakeShape(1, kInH, kInW, kConvOutC)},
                                       {pool, MakeShape(1, kPoolH, kPoolW, kConvOutC)}));

  // The pooled NHWC tensor flattened is the FC input row.
  ref::FullyConnectedQuant fc_quant;
  fc_quant.input_zero_point = kConvOutZeroPoint;
  fc_quant.output_zero_point = kLogitZeroPoint;
  fc_quant.output_requant = kFcRequant.data();
  constexpr int32_t kFcIn = static_cast<int32_t>(kPoolElements);
  SQHOI_RETURN_IF_ERROR(ref::FullyConnected({}, fc_quant, {pool, MakeShape(1, kFcIn)},
                                            {kFcWeights.data(), MakeShape(kClasses, kFcIn)},
                                            {kFcBias.data(), MakeShape(kClasses)},
                                            {logits, MakeShape(1, kClasses)}));
  return Status::Ok();
}

Status RunPipelineFrames(uint8_t* arena, size_t arena_bytes, PipelineResult* result) {
  if (result == nullptr) return Status::Error(StatusCode::kInvalidArgument, "firmware pipeline: null result");
  uint32_t hash = kFnvOffsetBasis;
  for (int f = 0; f < kFrames; ++f) {
    const int8_t* frame = kTestFrames.data() + static_cast<size_t>(f) * kFrameElements;
    SQHOI_RETURN_IF_ERROR(RunPipelineFrame(frame, arena, arena_bytes, result->logits[f]));
    hash = Fnv1a(result->logits[f], kClasses, hash);
  }
  result->checksum = hash;
  return Status::Ok();
}

}  // namespace sqhoi::firmware
