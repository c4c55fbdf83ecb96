// sqhoi-bench's bounded statistics (tools/bench/sqhoi_bench/profile.hpp):
// exact below the reservoir's capacity, bounded memory above it, exact
// count / mean / max always, and the same reservoir on every run.
#include <gtest/gtest.h>

#include <cstdint>

#include "tools/bench/sqhoi_bench/profile.hpp"

namespace sqhoi::bench {
namespace {

TEST(BenchSamples, PercentilesAreExactUpToTheCapacity) {
  Samples s(100);
  for (int i = 100; i >= 1; --i) s.Add(i);  // 1..100 in reverse
  const Stats st = Summarize(s);
  EXPECT_EQ(st.p50, 50);
  EXPECT_EQ(st.p90, 90);
  EXPECT_EQ(st.p99, 99);
  EXPECT_EQ(st.max, 100);
  EXPECT_DOUBLE_EQ(st.mean, 50.5);
}

TEST(BenchSamples, MemoryStaysAtTheCapacityAndCountMeanMaxStayExact) {
  Samples s(256);
  for (int64_t i = 0; i < 200000; ++i) s.Add(static_cast<double>(i % 1000));
  EXPECT_EQ(s.kept().size(), 256u);
  EXPECT_EQ(s.count(), 200000);
  const Stats st = Summarize(s);
  EXPECT_EQ(st.max, 999);
  EXPECT_DOUBLE_EQ(st.mean, 499.5);
  // A uniform reservoir of a uniform stream: the median lands near 500
  // (256 samples: a few percent either way).
  EXPECT_GT(st.p50, 400);
  EXPECT_LT(st.p50, 600);
}

TEST(BenchSamples, TheReservoirRepeatsRunToRun) {
  Samples a(64), b(64);
  for (int i = 0; i < 10000; ++i) a.Add(i), b.Add(i);
  EXPECT_EQ(a.kept(), b.kept());
}

TEST(BenchSamples, EmptyIsAllZero) {
  const Stats st = Summarize(Samples());
  EXPECT_EQ(st.p50, 0);
  EXPECT_EQ(st.max, 0);
  EXPECT_EQ(st.mean, 0);
}

}  // namespace
}  // namespace sqhoi::bench
