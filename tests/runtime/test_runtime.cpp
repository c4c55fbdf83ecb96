// Runtime behaviour on the hand-built tiny plan: ring order, warm-up padding,
// streaming == offline, reset, image formats and every misuse error.
#include <gtest/gtest.h>

#include <cstring>

#include "kernels/variant.hpp"
#include "runtime/runtime.hpp"
#include "runtime/target.hpp"
#include "tests/runtime/tiny_plan.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;

struct Fixture {
  TinyPlan tiny;
  alignas(64) uint8_t arena[2048] = {};
  Runtime rt;
  float hand[kTinyHandBytes] = {};
  float joints[kTinyT * 2 * 21 * 3] = {};
  Result result;
  Fixture() {
    result.hand_params = hand;
    result.hand_params_capacity = kTinyHandBytes;
  }
  Status Init() { return rt.Init(tiny.plan, arena, sizeof(arena)); }
  Status Push(int k) {
    uint8_t rgb[kTinyD];
    TinyFrame(k, rgb);
    return rt.push_frame({rgb, kTinyW, kTinyH, kTinyW * 3, PixelFormat::kRGB8});
  }
};

// Dequantized feature row the clip should hold for frame k.
void ExpectRow(const float* hand, int row, int k) {
  uint8_t rgb[kTinyD];
  int8_t f[kTinyD];
  TinyFrame(k, rgb);
  TinyFeature(rgb, f);
  for (int i = 0; i < kTinyD; ++i)
    EXPECT_EQ(hand[row * kTinyD + i], kFeatureQ.scale * static_cast<float>(f[i] - kFeatureQ.zero_point))
        << "row " << row << " frame " << k << " byte " << i;
}

TEST(Runtime, TinyPlanIsValid) {
  TinyPlan tiny;
  const Status s = ValidatePlan(tiny.plan);
  EXPECT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
}

// A package built for the other architecture's target (here: plain weights,
// so only the ISA differs) is refused at Init, naming the target and its ISA.
TEST(Runtime, InitRefusesACpuWithoutThePackageTargetsIsa) {
  Fixture f;
#if defined(__x86_64__)
  f.tiny.plan.target = Target::kAarch64DotProd;
  const char* want = "runtime: package target aarch64-dotprod needs the Armv8.2 dot product (ASIMDDP), which this CPU or build lacks";
#else
  f.tiny.plan.target = Target::kX86Avx2;
  const char* want = "runtime: package target x86-avx2 needs AVX2, which this CPU or build lacks";
#endif
  const Status s = f.Init();
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  EXPECT_STREQ(s.message, want);
  EXPECT_FALSE(f.rt.initialized());
  f.tiny.plan.target = Target::kPortable;  // the portable target runs everywhere
  EXPECT_TRUE(f.Init().ok());
}

// A package's kernel scratch is planned for its target's variants only
// (TargetInfo::runs): a package refuses to run while a variant its target
// plans no scratch for is active (an x86-avx2 package on an AVX-512 CPU),
// naming why, and runs once scalar is.
TEST(Runtime, RefusesAnActiveVariantThePackageTargetPlansNoScratchFor) {
  Fixture f;
#if defined(__aarch64__)
  f.tiny.plan.target = Target::kAarch64DotProd;
#elif defined(__ARM_FEATURE_MVE)
  f.tiny.plan.target = Target::kCortexM55;
#else
  f.tiny.plan.target = Target::kX86Avx2;
#endif
  const Status init = f.Init();
  if (!init.ok()) GTEST_SKIP() << init.message;  // a CPU without the target's ISA: the test above
  if ((FindTarget(f.tiny.plan.target)->runs & VariantBit(kernels::BestKernelVariant())) == 0) {
    const Status s = f.Push(0);
    EXPECT_EQ(s.code, StatusCode::kFailedPrecondition);
    EXPECT_STREQ(s.message, "runtime: the active kernel variant is not one the package's target plans scratch for");
    EXPECT_EQ(s.found, static_cast<int64_t>(kernels::BestKernelVariant()));
  }
  ASSERT_TRUE(kernels::SetKernelVariant(kernels::KernelVariant::kScalar).ok());
  EXPECT_TRUE(f.Push(0).ok());
  EXPECT_TRUE(f.rt.infer(&f.result).ok());
  kernels::ResetKernelVariant();
}

// A cortex-m55 package needs Helium: a host CPU is refused at Init.
TEST(Runtime, InitRefusesACortexM55PackageWithoutHelium) {
  if (kernels::KernelVariantSupported(kernels::KernelVariant::kHelium)) GTEST_SKIP() << "this build runs Helium";
  Fixture f;
  f.tiny.plan.target = Target::kCortexM55;
  const Status s = f.Init();
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  EXPECT_STREQ(s.message, "runtime: package target cortex-m55 needs Helium (MVE), which this CPU or build lacks");
}

TEST(Runtime, InferReadsTheLastTFramesOldestFirstAfterTheRingWraps) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  const int pushed = 2 * kTinyT + 3;
  for (int k = 0; k < pushed; ++k) ASSERT_TRUE(f.Push(k).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  EXPECT_EQ(f.result.frames, kTinyT);
  for (int row = 0; row < kTinyT; ++row) ExpectRow(f.hand, row, pushed - kTinyT + row);
}

TEST(Runtime, PaddedRingSlotsKeepTemporalOrder) {
  Fixture f;
  f.tiny.plan.ring_slot_bytes = 64;  // slot stride above d, as codegen pads for alignment
  f.tiny.plan.arena_bytes = kTinyRingOffset + kTinyT * 64;
  ASSERT_TRUE(f.Init().ok());
  const int pushed = kTinyT + 2;
  for (int k = 0; k < pushed; ++k) ASSERT_TRUE(f.Push(k).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  for (int row = 0; row < kTinyT; ++row) ExpectRow(f.hand, row, pushed - kTinyT + row);
}

TEST(Runtime, WarmUpFillsMissingPositionsWithRealZero) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  ASSERT_TRUE(f.Push(0).ok());
  ASSERT_TRUE(f.Push(1).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  EXPECT_EQ(f.result.frames, 2);
  ExpectRow(f.hand, 0, 0);
  ExpectRow(f.hand, 1, 1);
  for (int i = 2 * kTinyD; i < kTinyT * kTinyD; ++i) EXPECT_EQ(f.hand[i], 0.0f) << i;
}

TEST(Runtime, ConcatRequantizesTheConstantTail) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  ASSERT_TRUE(f.Push(0).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  for (int i = 0; i < kTinyPadBytes; ++i) {
    const int32_t q = Clamp(kFeatureQ.zero_point + kPadToFeature.Apply(TinyPad(i) - kPadQ.zero_point), -128, 127);
    EXPECT_EQ(f.hand[kTinyT * kTinyD + i], kFeatureQ.scale * static_cast<float>(q - kFeatureQ.zero_point)) << i;
  }
}

TEST(Runtime, LogitsAndArgmaxComeFromTheOldestFrame) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  for (int k = 0; k < 6; ++k) ASSERT_TRUE(f.Push(k).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  uint8_t rgb[kTinyD];
  int8_t feat[kTinyD];
  TinyFrame(6 - kTinyT, rgb);
  TinyFeature(rgb, feat);
  float expected[5];
  for (int i = 0; i < 5; ++i) expected[i] = 0.125f * static_cast<float>(TinyTable(feat[i]) - 1);
  int best = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(f.result.action_logits[i], expected[i]);
    if (expected[i] > expected[best]) best = i;
  }
  EXPECT_EQ(f.result.action, best);
  EXPECT_EQ(f.result.actions, 5);
  EXPECT_EQ(f.result.verbs, 3);
  EXPECT_EQ(f.result.nouns, 2);
  EXPECT_EQ(f.result.verb_logits[0], 0.125f * static_cast<float>(TinyTable(feat[5]) - 1));
  EXPECT_EQ(f.result.noun_logits[1], 0.125f * static_cast<float>(TinyTable(feat[9]) - 1));
  EXPECT_EQ(f.result.theta_raw[10], 0.0625f * static_cast<float>(TinyTable(feat[10]) + 2));
}

TEST(Runtime, StreamingEqualsOfflineClipBitForBit) {
  for (int pushed : {1, 3, kTinyT, 3 * kTinyT + 1}) {
    Fixture f;
    ASSERT_TRUE(f.Init().ok());
    for (int k = 0; k < pushed; ++k) ASSERT_TRUE(f.Push(k).ok());
    ASSERT_TRUE(f.rt.infer(&f.result).ok());

    Fixture g;
    ASSERT_TRUE(g.Init().ok());
    const int valid = pushed < kTinyT ? pushed : kTinyT;
    int8_t features[kTinyT * kTinyD];
    for (int i = 0; i < valid; ++i) {
      uint8_t rgb[kTinyD];
      TinyFrame(pushed - valid + i, rgb);
      ASSERT_TRUE(g.rt.run_frame({rgb, kTinyW, kTinyH, kTinyW * 3, PixelFormat::kRGB8}, features + i * kTinyD).ok());
    }
    ASSERT_TRUE(g.rt.infer_clip(features, valid, &g.result).ok());
    EXPECT_EQ(g.rt.frame_count(), 0);  // the offline path leaves the ring alone
    EXPECT_EQ(std::memcmp(f.hand, g.hand, sizeof(f.hand)), 0) << "pushed " << pushed;
    EXPECT_EQ(std::memcmp(f.result.action_logits, g.result.action_logits, sizeof(f.result.action_logits)), 0);
    EXPECT_EQ(std::memcmp(f.result.theta_raw, g.result.theta_raw, sizeof(f.result.theta_raw)), 0);
    EXPECT_EQ(f.result.frames, g.result.frames);
  }
}

TEST(Runtime, JointsAreForwardKinematicsOfThePresentFramesHandParams) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  f.result.joints = f.joints;
  f.result.joints_capacity = sizeof(f.joints) / sizeof(float);
  for (float& j : f.joints) j = -7.0f;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(f.Push(k).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  constexpr int kPerFrame = 2 * 21 * 3;
  for (int frame = 0; frame < 3; ++frame) {
    float params[2][61];
    std::memcpy(params, f.hand + frame * 122, sizeof(params));
    float want[2][21][3];
    ASSERT_TRUE(geometry::hands_forward_kinematics(geometry::kHandModel, params, want).ok());
    EXPECT_EQ(std::memcmp(want, f.joints + frame * kPerFrame, sizeof(want)), 0) << "frame " << frame;
  }
  for (int i = 3 * kPerFrame; i < kTinyT * kPerFrame; ++i) ASSERT_EQ(f.joints[i], -7.0f) << "padded frame written";
}

TEST(Runtime, ThetaIsTheGeometryDecodeOfTheRawHead) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  ASSERT_TRUE(f.Push(3).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  float want[kThetaSize];
  ASSERT_TRUE(geometry::decode_theta_raw(f.result.theta_raw, want).ok());
  EXPECT_EQ(std::memcmp(want, f.result.theta, sizeof(want)), 0);
  EXPECT_GT(f.result.theta[0], 0.1f);  // e1 = 0.1 + 1.8 sigmoid
  EXPECT_TRUE(f.result.has_geometry);
}

TEST(Runtime, InitRejectsAnInvalidHandModel) {
  Fixture f;
  f.tiny.plan.hand_model.parents[3] = 9;  // a parent after its child
  EXPECT_EQ(f.Init().code, StatusCode::kInvalidArgument);
}

TEST(Runtime, ResetForgetsFrames) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(f.Push(k).ok());
  ASSERT_TRUE(f.rt.reset().ok());
  EXPECT_EQ(f.rt.frame_count(), 0);
  EXPECT_EQ(f.rt.infer(&f.result).code, StatusCode::kFailedPrecondition);
  ASSERT_TRUE(f.Push(42).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  EXPECT_EQ(f.result.frames, 1);
  ExpectRow(f.hand, 0, 42);
}

TEST(Runtime, BgrAndStridedFramesMatchPackedRgb) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  uint8_t rgb[kTinyD];
  TinyFrame(9, rgb);
  int8_t want[kTinyD], got[kTinyD];
  ASSERT_TRUE(f.rt.run_frame({rgb, kTinyW, kTinyH, kTinyW * 3, PixelFormat::kRGB8}, want).ok());
  uint8_t bgr_strided[kTinyH][16];
  std::memset(bgr_strided, 0xEE, sizeof(bgr_strided));
  for (int y = 0; y < kTinyH; ++y)
    for (int x = 0; x < kTinyW; ++x)
      for (int c = 0; c < 3; ++c) bgr_strided[y][x * 3 + c] = rgb[(y * kTinyW + x) * 3 + (2 - c)];
  ASSERT_TRUE(f.rt.run_frame({&bgr_strided[0][0], kTinyW, kTinyH, 16, PixelFormat::kBGR8}, got).ok());
  EXPECT_EQ(std::memcmp(want, got, sizeof(want)), 0);
}

// Observer hooks: events recorded in call order.
struct HookLog {
  struct Event {
    bool before;
    const Op* op;
    bool clip_plan;
  };
  Event events[32];
  int count = 0;
  static void Before(void* ctx, const Plan&, const Op& op, bool clip_plan, const uint8_t*) {
    auto* log = static_cast<HookLog*>(ctx);
    if (log->count < 32) log->events[log->count] = {true, &op, clip_plan};
    ++log->count;
  }
  static void After(void* ctx, const Plan&, const Op& op, bool clip_plan, const uint8_t*) {
    auto* log = static_cast<HookLog*>(ctx);
    if (log->count < 32) log->events[log->count] = {false, &op, clip_plan};
    ++log->count;
  }
};

TEST(Runtime, ObserverBracketsEveryOpInPlanOrder) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  HookLog log;
  OpObserver observer;
  observer.before_op = HookLog::Before;
  observer.after_op = HookLog::After;
  observer.context = &log;
  f.rt.set_observer(observer);
  ASSERT_TRUE(f.Push(3).ok());
  ASSERT_TRUE(f.rt.infer(&f.result).ok());
  const Table<Op>& frame = f.tiny.plan.frame_ops;
  const Table<Op>& clip = f.tiny.plan.clip_ops;
  ASSERT_EQ(log.count, 2 * (frame.size + clip.size));
  for (int i = 0; i < frame.size + clip.size; ++i) {
    const bool clip_plan = i >= frame.size;
    const Op* op = clip_plan ? &clip[i - frame.size] : &frame[i];
    for (int k = 0; k < 2; ++k) {
      const HookLog::Event& e = log.events[2 * i + k];
      EXPECT_EQ(e.before, k == 0) << "event " << 2 * i + k;
      EXPECT_EQ(e.op, op) << "event " << 2 * i + k;
      EXPECT_EQ(e.clip_plan, clip_plan) << "event " << 2 * i + k;
    }
  }
}

TEST(Runtime, ObserverHooksAreEachOptional) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  HookLog before_only, after_only;
  OpObserver b;
  b.before_op = HookLog::Before;
  b.context = &before_only;
  f.rt.set_observer(b);
  ASSERT_TRUE(f.Push(1).ok());
  f.rt.set_observer({HookLog::After, &after_only});  // the two-field form: after_op only
  ASSERT_TRUE(f.Push(2).ok());
  const int ops = f.tiny.plan.frame_ops.size;
  EXPECT_EQ(before_only.count, ops);
  EXPECT_EQ(after_only.count, ops);
  for (int i = 0; i < ops; ++i) {
    EXPECT_TRUE(before_only.events[i].before);
    EXPECT_FALSE(after_only.events[i].before);
  }
  f.rt.set_observer({});
  ASSERT_TRUE(f.Push(4).ok());
  EXPECT_EQ(before_only.count + after_only.count, 2 * ops);  // cleared: no more calls
}

TEST(Runtime, CallsBeforeInitFailWithPrecondition) {
  Runtime rt;
  Result r;
  uint8_t px[12] = {};
  EXPECT_EQ(rt.push_frame({px, 2, 2, 6, PixelFormat::kRGB8}).code, StatusCode::kFailedPrecondition);
  EXPECT_EQ(rt.infer(&r).code, StatusCode::kFailedPrecondition);
  EXPECT_EQ(rt.reset().code, StatusCode::kFailedPrecondition);
}

TEST(Runtime, InitRejectsSmallUnalignedOrNullArenas) {
  Fixture f;
  Status s = f.rt.Init(f.tiny.plan, f.arena, f.tiny.plan.arena_bytes - 1);
  EXPECT_EQ(s.code, StatusCode::kBufferTooSmall);
  EXPECT_EQ(s.expected, f.tiny.plan.arena_bytes);
  EXPECT_EQ(s.found, f.tiny.plan.arena_bytes - 1);
  EXPECT_EQ(f.rt.Init(f.tiny.plan, f.arena + 1, 1500).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(f.rt.Init(f.tiny.plan, nullptr, 1500).code, StatusCode::kInvalidArgument);
  EXPECT_FALSE(f.rt.initialized());
}

TEST(Runtime, PushFrameRejectsWrongImages) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  uint8_t px[64] = {};
  Status s = f.rt.push_frame({px, 3, 2, 9, PixelFormat::kRGB8});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message, "push_frame: image width");
  EXPECT_EQ(s.expected, kTinyW);
  EXPECT_EQ(s.found, 3);
  EXPECT_STREQ(f.rt.push_frame({px, 2, 1, 6, PixelFormat::kRGB8}).message, "push_frame: image height");
  EXPECT_STREQ(f.rt.push_frame({px, 2, 2, 5, PixelFormat::kRGB8}).message, "push_frame: row stride below width * 3");
  EXPECT_STREQ(f.rt.push_frame({nullptr, 2, 2, 6, PixelFormat::kRGB8}).message, "push_frame: image data is null");
  EXPECT_EQ(f.rt.push_frame({px, 2, 2, 6, static_cast<PixelFormat>(7)}).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(f.rt.frame_count(), 0);  // rejected frames never enter the ring
}

TEST(Runtime, InferRejectsMissingFramesNullResultAndSmallBuffers) {
  Fixture f;
  ASSERT_TRUE(f.Init().ok());
  EXPECT_EQ(f.rt.infer(&f.result).code, StatusCode::kFailedPrecondition);
  ASSERT_TRUE(f.Push(0).ok());
  EXPECT_EQ(f.rt.infer(nullptr).code, StatusCode::kInvalidArgument);
  f.result.hand_params_capacity = kTinyHandBytes - 1;
  EXPECT_EQ(f.rt.infer(&f.result).code, StatusCode::kBufferTooSmall);
  f.result.hand_params_capacity = kTinyHandBytes;
  f.result.joints = f.joints;
  f.result.joints_capacity = 10;
  EXPECT_EQ(f.rt.infer(&f.result).code, StatusCode::kBufferTooSmall);
  int8_t feat[kTinyT * kTinyD] = {};
  f.result.joints = nullptr;
  EXPECT_EQ(f.rt.infer_clip(feat, 0, &f.result).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(f.rt.infer_clip(feat, kTinyT + 1, &f.result).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(f.rt.infer_clip(static_cast<const int8_t*>(nullptr), 1, &f.result).code, StatusCode::kInvalidArgument);
  // The tiny package's features are int8: the int16 overloads name the type mismatch.
  ASSERT_EQ(f.rt.feature_dtype(), DType::kInt8);
  const int16_t feat16[kTinyT * kTinyD] = {};
  const Status wrong = f.rt.infer_clip(feat16, 1, &f.result);
  EXPECT_EQ(wrong.code, StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(wrong.message).find("feature_dtype"), std::string::npos) << wrong.message;
}

}  // namespace
}  // namespace sqhoi
