// The soak test of the shipped package (edge_trained_16x8): SQHOI_SOAK_FRAMES
// push_frame calls (50,000 in an optimized build) with an infer every tenth
// frame and a reset midway make no heap call after Init, every call succeeds,
// the resident set does not grow after warm-up, and afterwards the runtime
// still gives the bits a fresh one gives (no state drifts).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "edge_trained_16x8_model.hpp"
#include "tests/models/package_helpers.hpp"
#include "tests/runtime/heap_counter.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;
namespace pkg = sqhoi_models::edge_trained_16x8;

// The resident set now, in KiB: /proc/self/statm read with open/read into a
// stack buffer (no allocation, so safe while the heap counter is armed).
long RssKib() {
  char text[128] = {};
  const int fd = open("/proc/self/statm", O_RDONLY);
  if (fd < 0) return -1;
  const ssize_t n = read(fd, text, sizeof(text) - 1);
  close(fd);
  if (n <= 0) return -1;
  long size_pages = 0, resident_pages = 0;
  if (std::sscanf(text, "%ld %ld", &size_pages, &resident_pages) != 2) return -1;
  return resident_pages * (sysconf(_SC_PAGESIZE) / 1024);
}

// One clip streamed from reset, then infer.
void StreamClip(Runtime& rt, const tools::Clip& clip, Outputs& o) {
  ASSERT_TRUE(rt.reset().ok());
  for (int i = 0; i < clip.frames; ++i) ASSERT_TRUE(rt.push_frame(Frame(clip, i)).ok());
  ASSERT_TRUE(rt.infer(&o.r).ok());
}

TEST(Soak, ShippedPackageStreamsWithoutHeapCallsOrGrowth) {
  constexpr int kFrames = SQHOI_SOAK_FRAMES;
  constexpr int kWarmup = 1000;
  const Plan& plan = pkg::plan();
  const ModelConfig& c = plan.config;
  const tools::Clip clip = tools::SyntheticClip(11, c.frames, c.image_height, c.image_width, c.frames);
  Arena a(plan.arena_bytes);
  Outputs o(plan);
  Runtime rt;
  ASSERT_TRUE(rt.Init(plan, a.data, plan.arena_bytes).ok());
  int failures = 0, infers = 0;
  long rss_after_warmup = 0;
  long calls = 0;
  {
    HeapCounter counter;
    for (int k = 0; k < kFrames; ++k) {
      if (!rt.push_frame(Frame(clip, k)).ok()) ++failures;
      if (k % 10 == 9) {
        if (!rt.infer(&o.r).ok()) ++failures;
        ++infers;
      }
      if (k == kFrames / 2 && !rt.reset().ok()) ++failures;
      if (k == kWarmup) rss_after_warmup = RssKib();
    }
    calls = counter.calls();
  }
  const long rss_end = RssKib();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(infers, kFrames / 10);
  EXPECT_EQ(calls, 0) << "heap calls after Init";
  ASSERT_GT(rss_after_warmup, 0) << "cannot read /proc/self/statm";
  // Flat: no more than a few pages of growth over the whole run (a leak of
  // 8 bytes per frame would be 390 KiB at 50,000 frames).
  EXPECT_LE(rss_end - rss_after_warmup, 64) << "KiB of resident set growth after warm-up";
  std::fprintf(stderr, "soak: %d frames, %d infers, %ld heap calls, RSS %ld KiB after warm-up, %ld KiB at end\n",
               kFrames, infers, calls, rss_after_warmup, rss_end);

  Outputs soaked(plan), fresh(plan);
  StreamClip(rt, clip, soaked);
  Arena a2(plan.arena_bytes);
  Runtime rt2;
  ASSERT_TRUE(rt2.Init(plan, a2.data, plan.arena_bytes).ok());
  StreamClip(rt2, clip, fresh);
  ExpectBitIdentical(soaked, fresh);
}

}  // namespace
}  // namespace sqhoi
