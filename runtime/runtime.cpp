#include "runtime/runtime.hpp"

#include <cstring>

#include "runtime/op_runner.hpp"
#include "runtime/postprocess.hpp"
#include "runtime/target.hpp"

namespace sqhoi {
namespace {

constexpr Status Precondition(const char* msg) { return Status::Error(StatusCode::kFailedPrecondition, msg); }
constexpr Status Invalid(const char* msg, int64_t expected = 0, int64_t found = 0) {
  return Status::Error(StatusCode::kInvalidArgument, msg, expected, found);
}

}  // namespace

Status Runtime::Init(const Plan& plan, uint8_t* arena, int64_t arena_bytes) {
  plan_ = nullptr;
  count_ = 0;
  SQHOI_RETURN_IF_ERROR(ValidatePlan(plan));
  const TargetInfo& target = *FindTarget(plan.target);  // ValidatePlan: a known target
  if (!kernels::KernelVariantSupported(target.isa))
    return Status::Error(StatusCode::kUnsupported, target.unsupported_message, static_cast<int64_t>(target.isa),
                         static_cast<int64_t>(kernels::BestKernelVariant()));
  if (arena == nullptr) return Invalid("runtime: arena is null");
  if (reinterpret_cast<uintptr_t>(arena) % kPlanAlignment != 0)
    return Invalid("runtime: arena not 64-byte aligned", 0, static_cast<int64_t>(reinterpret_cast<uintptr_t>(arena) % kPlanAlignment));
  if (plan.blob_bytes > 0 && reinterpret_cast<uintptr_t>(plan.blob) % kPlanAlignment != 0)
    return Invalid("runtime: weights blob not 64-byte aligned");
  SQHOI_RETURN_IF_ERROR(geometry::validate(plan.hand_model));
  if (arena_bytes < plan.arena_bytes)
    return Status::Error(StatusCode::kBufferTooSmall, "runtime: arena smaller than the plan's arena_bytes", plan.arena_bytes, arena_bytes);
  plan_ = &plan;
  arena_ = arena;
  return Status::Ok();
}

int32_t Runtime::valid_frames() const {
  if (plan_ == nullptr) return 0;
  return count_ < plan_->config.frames ? static_cast<int32_t>(count_) : plan_->config.frames;
}

Status Runtime::reset() {
  if (plan_ == nullptr) return Precondition("runtime: reset before Init");
  count_ = 0;
  return Status::Ok();
}

Status Runtime::CheckImage(const ImageView& image) const {
  if (plan_ == nullptr) return Precondition("runtime: push_frame before Init");
  if (image.data == nullptr) return Invalid("push_frame: image data is null");
  if (image.format != PixelFormat::kRGB8 && image.format != PixelFormat::kBGR8)
    return Invalid("push_frame: pixel format must be RGB8 or BGR8", 0, static_cast<int64_t>(image.format));
  if (image.width != plan_->config.image_width) return Invalid("push_frame: image width", plan_->config.image_width, image.width);
  if (image.height != plan_->config.image_height) return Invalid("push_frame: image height", plan_->config.image_height, image.height);
  if (image.stride_bytes < int64_t{image.width} * 3) return Invalid("push_frame: row stride below width * 3", int64_t{image.width} * 3, image.stride_bytes);
  return Status::Ok();
}

Status Runtime::RunOps(const Table<Op>& ops, int32_t valid, bool clip_plan) {
  // The active variant may change after Init (SetKernelVariant); scratch is
  // planned only for the variants the package's target runs.
  const kernels::KernelVariant active = kernels::ActiveKernelVariant();
  if ((FindTarget(plan_->target)->runs & VariantBit(active)) == 0)
    return Status::Error(StatusCode::kFailedPrecondition,
                         "runtime: the active kernel variant is not one the package's target plans scratch for",
                         static_cast<int64_t>(plan_->target), static_cast<int64_t>(active));
  const OpResources resources{&parallel_};
  for (int32_t i = 0; i < ops.size; ++i) {
    if (observer_.before_op != nullptr) observer_.before_op(observer_.context, *plan_, ops[i], clip_plan, arena_);
    const Status s = RunOp(*plan_, ops[i], arena_, valid, resources);
    if (!s.ok()) return s.AtOp((clip_plan ? plan_->frame_ops.size : 0) + i, PlanName(*plan_, ops[i].name));
    if (observer_.after_op != nullptr) observer_.after_op(observer_.context, *plan_, ops[i], clip_plan, arena_);
  }
  return Status::Ok();
}

Status Runtime::RunFramePlan(const ImageView& image) {
  // Input quantization: q = pixel - 128 (scale 1/255, zero point -128).
  int8_t* dst = reinterpret_cast<int8_t*>(ArenaBytes(*plan_, arena_, plan_->frame_input));
  const bool bgr = image.format == PixelFormat::kBGR8;
  for (int32_t y = 0; y < image.height; ++y) {
    const uint8_t* row = image.data + y * image.stride_bytes;
    for (int32_t x = 0; x < image.width; ++x, dst += 3, row += 3) {
      dst[0] = static_cast<int8_t>(row[bgr ? 2 : 0] - 128);
      dst[1] = static_cast<int8_t>(row[1] - 128);
      dst[2] = static_cast<int8_t>(row[bgr ? 0 : 2] - 128);
    }
  }
  return RunOps(plan_->frame_ops, 0, false);
}

Status Runtime::push_frame(const ImageView& image) {
  SQHOI_RETURN_IF_ERROR(CheckImage(image));
  SQHOI_RETURN_IF_ERROR(RunFramePlan(image));
  const int64_t slot = count_ % plan_->config.frames;
  std::memcpy(arena_ + plan_->ring_offset + slot * plan_->ring_slot_bytes,
              ArenaBytes(*plan_, arena_, plan_->frame_output), static_cast<size_t>(FeatureBytes()));
  ++count_;
  return Status::Ok();
}

DType Runtime::feature_dtype() const {
  return plan_ != nullptr ? plan_->tensors[plan_->frame_output].dtype : DType::kInt8;
}

int64_t Runtime::FeatureBytes() const { return plan_->tensors[plan_->frame_output].bytes; }

Status Runtime::RunFrameInto(const ImageView& image, void* feature, DType dtype) {
  SQHOI_RETURN_IF_ERROR(CheckImage(image));
  if (feature == nullptr) return Invalid("run_frame: feature buffer is null");
  if (dtype != feature_dtype())
    return Invalid("run_frame: the feature buffer's type is not the package's feature_dtype()",
                   static_cast<int64_t>(feature_dtype()), static_cast<int64_t>(dtype));
  SQHOI_RETURN_IF_ERROR(RunFramePlan(image));
  std::memcpy(feature, ArenaBytes(*plan_, arena_, plan_->frame_output), static_cast<size_t>(FeatureBytes()));
  return Status::Ok();
}

Status Runtime::run_frame(const ImageView& image, int8_t* feature) { return RunFrameInto(image, feature, DType::kInt8); }
Status Runtime::run_frame(const ImageView& image, int16_t* feature) {
  return RunFrameInto(image, feature, DType::kInt16);
}

Status Runtime::CheckResult(const Result* result) const {
  if (result == nullptr) return Invalid("infer: result is null");
  const int64_t frames = plan_->config.frames;
  if (result->hand_params != nullptr && result->hand_params_capacity < frames * 2 * kHandParamsPerHand)
    return Status::Error(StatusCode::kBufferTooSmall, "infer: result hand_params capacity below T*2*61",
                         frames * 2 * kHandParamsPerHand, result->hand_params_capacity);
  if (result->joints != nullptr && result->joints_capacity < frames * 2 * kKeypointsPerHand * 3)
    return Status::Error(StatusCode::kBufferTooSmall, "infer: result joints capacity below T*2*21*3",
                         frames * 2 * kKeypointsPerHand * 3, result->joints_capacity);
  if (result->hand_object != nullptr && result->hand_object_capacity < frames)
    return Status::Error(StatusCode::kBufferTooSmall, "infer: result hand_object capacity below T", frames,
                         result->hand_object_capacity);
  return Status::Ok();
}

Status Runtime::RunClipPlan(int32_t valid, Result* result) {
  // Rows valid..T-1 are padding: real 0, masked as keys by the plan.
  const TensorDesc& clip = plan_->tensors[plan_->clip_input];
  const int64_t row = FeatureBytes();  // int16 features have zero point 0: zero bytes
  std::memset(ArenaBytes(*plan_, arena_, plan_->clip_input) + valid * row, clip.q.zero_point,
              static_cast<size_t>((plan_->config.frames - valid) * row));
  SQHOI_RETURN_IF_ERROR(RunOps(plan_->clip_ops, valid, true));
  return WriteResult(*plan_, arena_, valid, result);
}

Status Runtime::infer(Result* result) {
  if (plan_ == nullptr) return Precondition("runtime: infer before Init");
  SQHOI_RETURN_IF_ERROR(CheckResult(result));
  if (count_ == 0) return Precondition("infer: no frame pushed since Init or reset");
  const int32_t valid = valid_frames();
  const int32_t frames = plan_->config.frames;
  const int64_t row = FeatureBytes(), slot_bytes = plan_->ring_slot_bytes;
  uint8_t* clip = ArenaBytes(*plan_, arena_, plan_->clip_input);
  const uint8_t* ring = arena_ + plan_->ring_offset;
  // Oldest present frame first: slots (count - valid + i) mod T.
  for (int32_t i = 0; i < valid; ++i) {
    const int64_t slot = (count_ - valid + i) % frames;
    std::memcpy(clip + i * row, ring + slot * slot_bytes, static_cast<size_t>(row));
  }
  return RunClipPlan(valid, result);
}

Status Runtime::InferClipFrom(const void* features, DType dtype, int32_t valid, Result* result) {
  if (plan_ == nullptr) return Precondition("runtime: infer_clip before Init");
  SQHOI_RETURN_IF_ERROR(CheckResult(result));
  if (features == nullptr) return Invalid("infer_clip: features is null");
  if (dtype != feature_dtype())
    return Invalid("infer_clip: the features' type is not the package's feature_dtype()",
                   static_cast<int64_t>(feature_dtype()), static_cast<int64_t>(dtype));
  if (valid < 1 || valid > plan_->config.frames) return Invalid("infer_clip: valid not in 1..T", plan_->config.frames, valid);
  std::memcpy(ArenaBytes(*plan_, arena_, plan_->clip_input), features, static_cast<size_t>(valid * FeatureBytes()));
  return RunClipPlan(valid, result);
}

Status Runtime::infer_clip(const int8_t* features, int32_t valid, Result* result) {
  return InferClipFrom(features, DType::kInt8, valid, result);
}
Status Runtime::infer_clip(const int16_t* features, int32_t valid, Result* result) {
  return InferClipFrom(features, DType::kInt16, valid, result);
}

}  // namespace sqhoi
