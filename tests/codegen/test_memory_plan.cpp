#include "codegen/plan/memory_plan.hpp"

#include <gtest/gtest.h>

#include <random>

namespace sqhoi::codegen {
namespace {

// Random lifetimes shaped like a network: each tensor is written at a step
// and read up to `span` steps later, sizes spread over three decades.
std::vector<PlanTensor> RandomTensors(uint32_t seed, int count, int span) {
  std::mt19937 rng(seed);
  std::vector<PlanTensor> t;
  for (int i = 0; i < count; ++i) {
    const int first = static_cast<int>(rng() % static_cast<uint32_t>(count));
    const int last = first + static_cast<int>(rng() % static_cast<uint32_t>(span));
    const int64_t bytes = int64_t{1} << (rng() % 14);
    t.push_back({"t" + std::to_string(i), bytes + static_cast<int64_t>(rng() % 100), first, last, -1});
  }
  return t;
}

TEST(MemoryPlan, RandomLifetimesNeverOverlapAndRespectTheLowerBound) {
  for (uint32_t seed = 1; seed <= 200; ++seed) {
    const auto tensors = RandomTensors(seed, 5 + static_cast<int>(seed % 60), 1 + static_cast<int>(seed % 9));
    ASSERT_FALSE(ValidateTensors(tensors).has_value());
    const MemoryPlan plan = PlanMemory(tensors);
    const auto err = VerifyPlan(tensors, plan);
    ASSERT_FALSE(err.has_value()) << "seed " << seed << ": " << *err;
    EXPECT_GE(plan.arena_bytes, plan.lower_bound) << "seed " << seed;
    EXPECT_EQ(plan.lower_bound, PeakLiveBytes(tensors));
    int64_t total = 0;
    for (const auto& x : tensors) total += AlignUp(x.bytes, kArenaAlignment);
    EXPECT_LE(plan.arena_bytes, total) << "seed " << seed;
  }
}

TEST(MemoryPlan, RandomLifetimesStayCloseToTheLowerBoundOnAverage) {
  double ratio_sum = 0;
  const int runs = 100;
  for (uint32_t seed = 1; seed <= runs; ++seed) {
    const auto tensors = RandomTensors(1000 + seed, 80, 6);
    const MemoryPlan plan = PlanMemory(tensors);
    ratio_sum += static_cast<double>(plan.arena_bytes) / static_cast<double>(plan.lower_bound);
  }
  // Best-fit over four orderings is typically within 1% of the peak.
  EXPECT_LT(ratio_sum / runs, 1.03);  // measured 1.0024
}

TEST(MemoryPlan, ChainOfEqualTensorsPingPongsBetweenTwoSlots) {
  std::vector<PlanTensor> t;
  for (int i = 0; i < 10; ++i) t.push_back({"x" + std::to_string(i), 1000, i, i + 1, -1});
  const MemoryPlan plan = PlanMemory(t);
  EXPECT_FALSE(VerifyPlan(t, plan).has_value());
  EXPECT_EQ(plan.lower_bound, 2 * 1024);
  EXPECT_EQ(plan.arena_bytes, 2 * 1024);
}

TEST(MemoryPlan, InPlaceResidualSharesItsInputBuffer) {
  // x -> conv -> y ; sum = x + y written over x ; sum -> z.
  std::vector<PlanTensor> t = {
      {"x", 4096, 0, 2, -1},
      {"y", 4096, 1, 2, -1},
      {"sum", 4096, 2, 3, 0},
      {"z", 4096, 3, 4, -1},
  };
  ASSERT_FALSE(ValidateTensors(t).has_value());
  const MemoryPlan plan = PlanMemory(t);
  EXPECT_FALSE(VerifyPlan(t, plan).has_value());
  EXPECT_EQ(plan.offsets[2], plan.offsets[0]);
  EXPECT_EQ(plan.lower_bound, 2 * 4096);  // x/sum counted once
  EXPECT_EQ(plan.arena_bytes, 2 * 4096);
}

TEST(MemoryPlan, AllOffsetsAre64ByteAligned) {
  const auto tensors = RandomTensors(7, 50, 5);
  const MemoryPlan plan = PlanMemory(tensors);
  for (int64_t off : plan.offsets) EXPECT_EQ(off % 64, 0);
  EXPECT_EQ(plan.arena_bytes % 64, 0);
}

TEST(MemoryPlan, PlanIsDeterministic) {
  const auto tensors = RandomTensors(11, 60, 7);
  const MemoryPlan a = PlanMemory(tensors);
  const MemoryPlan b = PlanMemory(tensors);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.arena_bytes, b.arena_bytes);
  EXPECT_EQ(a.strategy, b.strategy);
}

TEST(MemoryPlan, VerifierCatchesOverlappingLiveTensors) {
  std::vector<PlanTensor> t = {{"a", 128, 0, 3, -1}, {"b", 128, 2, 5, -1}};
  MemoryPlan plan;
  plan.offsets = {0, 64};
  plan.arena_bytes = 256;
  const auto err = VerifyPlan(t, plan);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("'a'"), std::string::npos);
  EXPECT_NE(err->find("'b'"), std::string::npos);
}

TEST(MemoryPlan, VerifierAllowsReuseOfDeadTensors) {
  std::vector<PlanTensor> t = {{"a", 128, 0, 1, -1}, {"b", 128, 2, 5, -1}};
  MemoryPlan plan;
  plan.offsets = {0, 0};
  plan.arena_bytes = 128;
  EXPECT_FALSE(VerifyPlan(t, plan).has_value());
}

TEST(MemoryPlan, VerifierCatchesMisalignmentAndOutOfArena) {
  std::vector<PlanTensor> t = {{"a", 100, 0, 1, -1}};
  MemoryPlan plan;
  plan.offsets = {32};
  plan.arena_bytes = 192;
  EXPECT_TRUE(VerifyPlan(t, plan).has_value());
  plan.offsets = {128};
  EXPECT_TRUE(VerifyPlan(t, plan).has_value());
}

TEST(MemoryPlan, VerifierRejectsAnInPlacePairAtDifferentOffsets) {
  std::vector<PlanTensor> t = {{"x", 128, 0, 2, -1}, {"sum", 128, 2, 3, 0}};
  MemoryPlan plan;
  plan.offsets = {0, 64};
  plan.arena_bytes = 192;
  EXPECT_TRUE(VerifyPlan(t, plan).has_value());
}

TEST(MemoryPlan, ValidationNamesTheBadTensor) {
  EXPECT_NE(ValidateTensors({{"neg", -1, 0, 0, -1}})->find("'neg'"), std::string::npos);
  EXPECT_NE(ValidateTensors({{"rev", 8, 3, 1, -1}})->find("'rev'"), std::string::npos);
  // reuse of a tensor still live after this one is written: illegal
  EXPECT_TRUE(ValidateTensors({{"x", 8, 0, 4, -1}, {"y", 8, 2, 3, 0}}).has_value());
  // two outputs claiming one input buffer
  EXPECT_TRUE(ValidateTensors({{"x", 8, 0, 2, -1}, {"y", 8, 2, 3, 0}, {"z", 8, 2, 3, 0}}).has_value());
  EXPECT_TRUE(ValidateTensors({{"x", 8, 0, 2, 5}}).has_value());
  EXPECT_FALSE(ValidateTensors({{"x", 8, 0, 2, -1}, {"y", 16, 2, 3, 0}}).has_value());
}

}  // namespace
}  // namespace sqhoi::codegen
