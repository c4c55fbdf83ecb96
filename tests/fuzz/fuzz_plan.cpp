// libFuzzer: ValidatePlan + Runtime::Init on mutated plan bytes. The input is
// XORed onto the bytes of the hand-built tiny plan (tests/runtime/tiny_plan.hpp):
// its tensor table, op tables, both op lists, the config, the arena and ring
// sizes and the I/O tensor indices, in that order (an empty input is the
// valid plan). A plan Init accepts then streams frames and infers: no
// mutation may crash, read or write out of bounds, or hang. (The blob and
// names sizes are the caller's word for its buffers and are not mutated.)
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>

#include "runtime/runtime.hpp"
#include "tests/runtime/tiny_plan.hpp"

namespace {

struct Cursor {
  const uint8_t* data;
  size_t size;
  void XorInto(void* target, size_t bytes) {
    auto* t = static_cast<uint8_t*>(target);
    for (size_t i = 0; i < bytes && size > 0; ++i, ++data, --size) t[i] ^= *data;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sqhoi;
  testing::TinyPlan tiny;
  Cursor in{data, size};
  in.XorInto(tiny.tensors, sizeof(tiny.tensors));
  in.XorInto(tiny.luts, sizeof(tiny.luts));
  in.XorInto(tiny.concats, sizeof(tiny.concats));
  in.XorInto(tiny.frame_ops, sizeof(tiny.frame_ops));
  in.XorInto(tiny.clip_ops, sizeof(tiny.clip_ops));
  in.XorInto(&tiny.plan.config, sizeof(tiny.plan.config));
  for (int64_t* field : {&tiny.plan.arena_bytes, &tiny.plan.ring_offset, &tiny.plan.ring_slot_bytes})
    in.XorInto(field, sizeof(*field));
  for (int16_t* field : {&tiny.plan.frame_input, &tiny.plan.frame_output, &tiny.plan.clip_input,
                         &tiny.plan.action_logits, &tiny.plan.verb_logits, &tiny.plan.noun_logits,
                         &tiny.plan.theta_raw, &tiny.plan.hand_params})
    in.XorInto(field, sizeof(*field));

  alignas(64) static uint8_t arena[4096];
  Runtime rt;
  if (!rt.Init(tiny.plan, arena, sizeof(arena)).ok()) return 0;
  const ModelConfig& c = tiny.plan.config;
  static uint8_t frame[64 * 64 * 3];
  if (int64_t{c.image_width} * c.image_height * 3 > static_cast<int64_t>(sizeof(frame))) return 0;
  for (int k = 0; k < 6; ++k) {
    for (size_t i = 0; i < sizeof(frame); ++i) frame[i] = static_cast<uint8_t>(i * 31 + k * 7);
    if (!rt.push_frame({frame, c.image_width, c.image_height, int64_t{c.image_width} * 3, PixelFormat::kRGB8}).ok())
      return 0;
  }
  float hand[4096], joints[4096];
  Result result;
  result.hand_params = hand, result.hand_params_capacity = 4096;
  result.joints = joints, result.joints_capacity = 4096;
  (void)rt.infer(&result);
  return 0;
}
