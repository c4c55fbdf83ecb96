// ValidatePlan rejects every corruption that could make an op read or write
// out of bounds, naming what is wrong.
#include <gtest/gtest.h>

#include <cstring>

#include "runtime/plan_check.hpp"
#include "tests/runtime/tiny_plan.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;

Status Corrupt(void (*edit)(TinyPlan&)) {
  TinyPlan t;
  edit(t);
  return ValidatePlan(t.plan);
}

TEST(PlanCheck, AcceptsTheTinyPlan) {
  TinyPlan t;
  EXPECT_TRUE(ValidatePlan(t.plan).ok());
}

TEST(PlanCheck, RejectsVersionMismatch) {
  const Status s = Corrupt([](TinyPlan& t) { t.plan.version = kPlanVersion + 1; });
  EXPECT_STREQ(s.message, "plan: version mismatch");
}

TEST(PlanCheck, RejectsAnUnknownTarget) {
  const Status s = Corrupt([](TinyPlan& t) { t.plan.target = static_cast<Target>(200); });
  EXPECT_STREQ(s.message, "plan: target unknown");
  EXPECT_EQ(s.found, 200);
}

// A portable plan keeps every weight plain: a packed layout there is refused.
TEST(PlanCheck, RejectsAPackedLayoutThePlansTargetDoesNotUse) {
  const Status s = Corrupt([](TinyPlan& t) { t.tensors[kPad].layout = WeightLayout::kVnni16x4; });
  EXPECT_STREQ(s.message, "plan: packed weights in a layout the plan's target does not use");
  EXPECT_EQ(s.found, kPad);
}

TEST(PlanCheck, RejectsTensorOutsideTheArena) {
  const Status s = Corrupt([](TinyPlan& t) { t.tensors[kAction].offset = t.plan.arena_bytes - 2; });
  EXPECT_STREQ(s.message, "plan: tensor outside its region");
  EXPECT_EQ(s.found, kAction);
}

TEST(PlanCheck, RejectsBytesThatDisagreeWithTheShape) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.tensors[kClip].bytes = 47; }).message,
               "plan: tensor bytes != elements * dtype size");
}

TEST(PlanCheck, RejectsTensorOverlappingTheRing) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.tensors[kTheta].offset = kTinyRingOffset + 4; }).message,
               "plan: an arena tensor overlaps the ring");
}

TEST(PlanCheck, RejectsOpIndexOutsideItsTable) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.clip_ops[2].index = 5; }).message,
               "plan: op index outside its kind's table");
}

// Op::scratch (plan v6) must be an arena uint8 tensor (the kernels' SIMD
// buffers); ValidatePlan also keeps it 64-byte aligned and off the ring.
TEST(PlanCheck, RejectsAnOpScratchThatIsNotAnArenaUint8Tensor) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.clip_ops[1].scratch = kPad; }).message,
               "plan: op output is not an arena tensor");
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.clip_ops[1].scratch = kAction; }).message,
               "plan: op tensor has the wrong dtype");
}

TEST(PlanCheck, RejectsOpWritingTheBlob) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.luts[1].output = kPad; }).message,
               "plan: op output is not an arena tensor");
}

TEST(PlanCheck, RejectsLutTableOutsideTheBlob) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.luts[0].table_offset = 500; }).message, "lut: table outside blob");
}

TEST(PlanCheck, RejectsConcatThatDoesNotFillItsOutput) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.concats[0].inputs[1] = kNoTensor; }).message,
               "concat: input elements != output elements");
}

// int16 inputs are for int16 (residual stream) outputs only.
TEST(PlanCheck, RejectsAnInt16InputOfAnInt8Concat) {
  const Status s = Corrupt([](TinyPlan& t) {
    t.tensors[kPad].dtype = DType::kInt16;
    t.tensors[kPad].shape = MakeShape(kTinyPadBytes / 2);
  });
  EXPECT_STREQ(s.message, "plan: op tensor has the wrong dtype");
  EXPECT_EQ(s.found, static_cast<int64_t>(DType::kInt16));
}

TEST(PlanCheck, RejectsClipQuantDifferentFromTheFeature) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.tensors[kClip].q.zero_point = 0; }).message,
               "plan: clip_input quant != frame_output quant");
}

TEST(PlanCheck, RejectsInconsistentConfig) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.plan.config.window = 3; }).message,
               "plan: config frames != segments * window");
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.plan.config.actions = kMaxClasses + 1; }).message,
               "plan: config actions not in 1..kMaxClasses");
}

TEST(PlanCheck, RejectsWrongOutputLengths) {
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.plan.config.verbs = 4; }).message, "plan: verb_logits index or length");
  EXPECT_STREQ(Corrupt([](TinyPlan& t) { t.plan.hand_params = kClip; }).message, "plan: hand_params index or length");
}

}  // namespace
}  // namespace sqhoi
