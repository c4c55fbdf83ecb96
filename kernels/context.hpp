// The first argument of every kernel entry point (CMSIS-NN's cmsis_nn_context):
// the caller's scratch memory and an optional parallel-for. Kernels keep no
// large buffer on their stack (at most 1 KiB per function, checked by the
// kernel_stack_usage test): a SIMD variant's working buffers live in
// `scratch`, which must hold the op's *ScratchBytes(..., variant) bytes, 64-byte
// aligned. The reference needs none (nullptr is fine); a variant that is
// short of scratch returns kBufferTooSmall naming the op, never runs partly.
#pragma once

#include <cstdint>

#include "kernels/parallel.hpp"
#include "kernels/status.hpp"

namespace sqhoi::kernels {

inline constexpr int64_t kScratchAlignment = 64;

struct KernelContext {
  void* scratch = nullptr;  // kScratchAlignment-aligned, or nullptr with scratch_bytes 0
  int64_t scratch_bytes = 0;
  const ParallelFor* parallel = nullptr;  // optional: convs split output pixels into tasks
};

// The element type of an op's activations, for the *ScratchBytes twins
// (codegen sizes scratch from plan dtypes, before any typed call).
enum class ActivationType : int32_t { kInt8 = 1, kInt16 = 2 };

template <typename T>
constexpr ActivationType ActivationTypeOf() {
  return sizeof(T) == 2 ? ActivationType::kInt16 : ActivationType::kInt8;
}

constexpr int64_t RoundUpScratch(int64_t bytes) {
  return (bytes + kScratchAlignment - 1) / kScratchAlignment * kScratchAlignment;
}

// Ok iff `context` holds `need` aligned scratch bytes; else kBufferTooSmall
// (or kInvalidArgument for a misaligned pointer) with `op_message`, a static
// string naming the op ("conv2d: scratch smaller than Conv2dScratchBytes").
inline Status CheckScratch(const KernelContext& context, int64_t need, const char* op_message) {
  if (need == 0) return Status::Ok();
  if (context.scratch == nullptr || context.scratch_bytes < need)
    return Status::Error(StatusCode::kBufferTooSmall, op_message, need,
                         context.scratch == nullptr ? 0 : context.scratch_bytes);
  if (reinterpret_cast<uintptr_t>(context.scratch) % kScratchAlignment != 0)
    return Status::Error(StatusCode::kInvalidArgument, "kernel scratch not 64-byte aligned", kScratchAlignment,
                         static_cast<int64_t>(reinterpret_cast<uintptr_t>(context.scratch) % kScratchAlignment));
  return Status::Ok();
}

}  // namespace sqhoi::kernels
