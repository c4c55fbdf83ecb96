// The generated edge package through the runtime: valid plan, streaming ==
// offline bit for bit (full ring after wrap-around and warm-up), the warm-up
// outputs do not depend on what the padding positions once held, and zero
// heap calls with the real kernels.
#include <gtest/gtest.h>

#include "edge_model.hpp"
#include "runtime/plan_check.hpp"
#include "tools/common/std_thread_parallel_for.hpp"
#include "tests/models/package_helpers.hpp"
#include "tests/runtime/heap_counter.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;
namespace pkg = sqhoi_models::edge;

tools::Clip TestClip(uint32_t seed) {
  const ModelConfig& c = pkg::plan().config;
  return tools::SyntheticClip(seed, c.frames, c.image_height, c.image_width, c.frames);
}

TEST(EdgePackage, PlanIsValidAndArenaMatchesTheHeader) {
  const Status s = ValidatePlan(pkg::plan());
  EXPECT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
  EXPECT_EQ(pkg::plan().arena_bytes, pkg::kArenaBytes);
  EXPECT_EQ(pkg::plan().config.frames * pkg::plan().ring_slot_bytes, pkg::kRingBytes);
}

// Streams `pushed` frames of a clip, then compares infer() with the offline
// path over the same last min(pushed, T) frames.
void ExpectStreamingEqualsOffline(int pushed) {
  const Plan& plan = pkg::plan();
  const int32_t T = plan.config.frames, d = plan.config.d_model;
  const tools::Clip clip = TestClip(11);
  Arena a(plan.arena_bytes), b(plan.arena_bytes);
  Runtime stream, offline;
  ASSERT_TRUE(stream.Init(plan, a.data, plan.arena_bytes).ok());
  ASSERT_TRUE(offline.Init(plan, b.data, plan.arena_bytes).ok());
  for (int k = 0; k < pushed; ++k) ASSERT_TRUE(stream.push_frame(Frame(clip, k)).ok());
  Outputs s(plan), o(plan);
  ASSERT_TRUE(stream.infer(&s.r).ok());
  const int valid = pushed < T ? pushed : T;
  std::vector<int8_t> features(static_cast<size_t>(T) * d);
  for (int i = 0; i < valid; ++i)
    ASSERT_TRUE(offline.run_frame(Frame(clip, pushed - valid + i), features.data() + static_cast<size_t>(i) * d).ok());
  ASSERT_TRUE(offline.infer_clip(features.data(), valid, &o.r).ok());
  EXPECT_EQ(s.r.frames, valid);
  ExpectBitIdentical(s, o);
}

TEST(EdgePackage, StreamingAfterWrapAroundEqualsOfflineClip) { ExpectStreamingEqualsOffline(pkg::kFrames + 5); }
TEST(EdgePackage, StreamingWarmUpEqualsOfflineClip) { ExpectStreamingEqualsOffline(3); }

TEST(EdgePackage, WarmUpIgnoresWhatTheRingHeldBeforeReset) {
  const Plan& plan = pkg::plan();
  Arena a(plan.arena_bytes), b(plan.arena_bytes);
  Runtime used, fresh;
  ASSERT_TRUE(used.Init(plan, a.data, plan.arena_bytes).ok());
  ASSERT_TRUE(fresh.Init(plan, b.data, plan.arena_bytes).ok());
  const tools::Clip other = TestClip(5), clip = TestClip(6);
  for (int k = 0; k < pkg::kFrames; ++k) ASSERT_TRUE(used.push_frame(Frame(other, k)).ok());
  ASSERT_TRUE(used.reset().ok());
  Outputs u(plan), f(plan);
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(used.push_frame(Frame(clip, k)).ok());
    ASSERT_TRUE(fresh.push_frame(Frame(clip, k)).ok());
  }
  ASSERT_TRUE(used.infer(&u.r).ok());
  ASSERT_TRUE(fresh.infer(&f.r).ok());
  EXPECT_EQ(u.r.frames, 2);
  ExpectBitIdentical(u, f);
}

TEST(EdgePackage, RealKernelsMakeNoHeapCall) {
  const Plan& plan = pkg::plan();
  Arena a(plan.arena_bytes);
  const tools::Clip clip = TestClip(3);
  Outputs o(plan);
  Runtime rt;
  int failures = 0;
  HeapCounter counter;  // armed after every buffer above exists
  if (!rt.Init(plan, a.data, plan.arena_bytes).ok()) ++failures;
  for (int k = 0; k < 2 * pkg::kFrames + 8; ++k) {
    if (!rt.push_frame(Frame(clip, k)).ok()) ++failures;
    if (k % 4 == 0 && !rt.infer(&o.r).ok()) ++failures;
  }
  const long calls = counter.calls();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(calls, 0);
}

// Convs on 3 and on 2 threads: every frame feature and the clip outputs are
// bit-identical to the single-thread runtime. (Packed weights:
// tests/models/test_packed_packages.cpp, the x86-avx512vnni packages.)
TEST(EdgePackage, ThreadsGiveBitIdenticalResults) {
  const Plan& plan = pkg::plan();
  const int32_t d = plan.config.d_model;
  const tools::Clip clip = TestClip(8);
  Arena a(plan.arena_bytes), b(plan.arena_bytes), c(plan.arena_bytes);
  tools::StdThreadParallelFor three(3), two(2);
  Runtime plain, fast, threads_only;
  ASSERT_TRUE(plain.Init(plan, a.data, plan.arena_bytes).ok());
  ASSERT_TRUE(fast.Init(plan, b.data, plan.arena_bytes).ok());
  ASSERT_TRUE(threads_only.Init(plan, c.data, plan.arena_bytes).ok());
  fast.set_parallel_for(three.get());
  threads_only.set_parallel_for(two.get());
  std::vector<int8_t> f_plain(static_cast<size_t>(d)), f_fast(f_plain.size()), f_threads(f_plain.size());
  for (int k = 0; k < pkg::kFrames + 2; ++k) {
    ASSERT_TRUE(plain.run_frame(Frame(clip, k), f_plain.data()).ok());
    ASSERT_TRUE(fast.run_frame(Frame(clip, k), f_fast.data()).ok());
    ASSERT_TRUE(threads_only.run_frame(Frame(clip, k), f_threads.data()).ok());
    ASSERT_EQ(f_fast, f_plain) << "frame " << k;
    ASSERT_EQ(f_threads, f_plain) << "frame " << k;
    ASSERT_TRUE(plain.push_frame(Frame(clip, k)).ok());
    ASSERT_TRUE(fast.push_frame(Frame(clip, k)).ok());
    ASSERT_TRUE(threads_only.push_frame(Frame(clip, k)).ok());
  }
  Outputs op(plan), of(plan), ot(plan);
  ASSERT_TRUE(plain.infer(&op.r).ok());
  ASSERT_TRUE(fast.infer(&of.r).ok());
  ASSERT_TRUE(threads_only.infer(&ot.r).ok());
  ExpectBitIdentical(of, op);
  ExpectBitIdentical(ot, op);
}

// With a thread pool built beforehand, push_frame and infer still make no
// heap call (from any thread).
TEST(EdgePackage, ThreadsMakeNoHeapCall) {
  const Plan& plan = pkg::plan();
  Arena a(plan.arena_bytes);
  const tools::Clip clip = TestClip(4);
  Outputs o(plan);
  tools::StdThreadParallelFor pool(3);
  Runtime rt;
  int failures = 0;
  if (!rt.Init(plan, a.data, plan.arena_bytes).ok()) ++failures;
  rt.set_parallel_for(pool.get());
  HeapCounter counter;
  for (int k = 0; k < pkg::kFrames + 4; ++k) {
    if (!rt.push_frame(Frame(clip, k)).ok()) ++failures;
    if (k % 4 == 0 && !rt.infer(&o.r).ok()) ++failures;
  }
  const long calls = counter.calls();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(calls, 0);
}

TEST(EdgePackage, WrongImageSizeIsRejectedWithTheExpectedSize) {
  const Plan& plan = pkg::plan();
  Arena a(plan.arena_bytes);
  Runtime rt;
  ASSERT_TRUE(rt.Init(plan, a.data, plan.arena_bytes).ok());
  std::vector<uint8_t> px(static_cast<size_t>(64) * 64 * 3);
  const Status s = rt.push_frame({px.data(), 64, 64, 64 * 3, PixelFormat::kRGB8});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.expected, pkg::kImageWidth);
  EXPECT_EQ(s.found, 64);
  EXPECT_EQ(rt.Init(plan, a.data, pkg::kArenaBytes - 64).code, StatusCode::kBufferTooSmall);
}

}  // namespace
}  // namespace sqhoi
