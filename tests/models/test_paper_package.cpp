// The paper package (seeded random weights, 40M parameters) runs: a valid
// plan, an arena (ring included) under 2 MiB, and one push_frame + infer with
// finite outputs and no heap call.
#include <gtest/gtest.h>

#include <cmath>

#include "paper_model.hpp"
#include "runtime/plan_check.hpp"
#include "tests/models/package_helpers.hpp"
#include "tests/runtime/heap_counter.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;
namespace pkg = sqhoi_models::paper;

// The 1 MiB goal: the stem's conv1 result (128x128x64, 1 MiB) is streamed
// through its max pool in stripes (the fused ConvOp), never whole.
TEST(PaperPackage, PlanIsValidAndArenaIncludingRingIsAtMostOneMiB) {
  const Status s = ValidatePlan(pkg::plan());
  EXPECT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
  EXPECT_EQ(pkg::plan().arena_bytes, pkg::kArenaBytes);
  EXPECT_LE(pkg::kArenaBytes, 1024 * 1024);
  EXPECT_EQ(pkg::plan().max_pools.size, 0) << "the stem's max pool runs fused into conv1";
}

TEST(PaperPackage, OneFrameThenInferGivesFiniteOutputsWithoutHeap) {
  const Plan& plan = pkg::plan();
  const ModelConfig& c = plan.config;
  const tools::Clip clip = tools::SyntheticClip(2, 1, c.image_height, c.image_width, 1);
  Arena a(plan.arena_bytes);
  Outputs o(plan);
  Runtime rt;
  Status init, push, infer;
  {
    HeapCounter counter;
    init = rt.Init(plan, a.data, plan.arena_bytes);
    push = rt.push_frame(Frame(clip, 0));
    infer = rt.infer(&o.r);
    EXPECT_EQ(counter.calls(), 0);
  }
  ASSERT_TRUE(init.ok()) << init.message;
  ASSERT_TRUE(push.ok()) << push.message;
  ASSERT_TRUE(infer.ok()) << infer.message;
  EXPECT_EQ(o.r.frames, 1);
  EXPECT_EQ(o.r.actions, c.actions);
  for (int i = 0; i < c.actions; ++i) EXPECT_TRUE(std::isfinite(o.r.action_logits[i]));
  for (float t : o.r.theta) EXPECT_TRUE(std::isfinite(t));
  for (int i = 0; i < 2 * 21 * 3; ++i) EXPECT_TRUE(std::isfinite(o.joints[static_cast<size_t>(i)]));
  EXPECT_GE(o.r.action, 0);
}

}  // namespace
}  // namespace sqhoi
