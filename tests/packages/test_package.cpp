// A built model package (edge or paper, see CMakeLists.txt): the emitted plan
// is memory-sound and its constexpr header agrees with the tables.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include SQHOI_PACKAGE_HEADER
#include <fstream>
#include <iterator>
#include <string>

#include "codegen/io/config.hpp"
#include "codegen/plan/plan_dataflow.hpp"
#include "runtime/plan_check.hpp"
#include "runtime/runtime.hpp"
#include "runtime/target.hpp"

namespace {

namespace pkg = SQHOI_PACKAGE_NS;

TEST(SQHOI_PACKAGE_SUITE, EveryReadSeesItsProducersBytes) {
  const auto err = sqhoi::codegen::CheckPlanDataflow(pkg::plan());
  EXPECT_FALSE(err.has_value()) << *err;
}

TEST(SQHOI_PACKAGE_SUITE, PassesTheRuntimesValidation) {
  const sqhoi::Status s = sqhoi::ValidatePlan(pkg::plan());
  EXPECT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
}

// The linked package runs: one frame and one infer through the runtime.
TEST(SQHOI_PACKAGE_SUITE, RunsOneFrameAndOneInfer) {
  static_assert(pkg::kArenaBytes % 64 == 0);
  alignas(64) static uint8_t arena[pkg::kArenaBytes];
  sqhoi::Runtime rt;
  ASSERT_TRUE(rt.Init(pkg::plan(), arena, pkg::kArenaBytes).ok());
  std::vector<uint8_t> frame(static_cast<size_t>(pkg::kImageHeight) * pkg::kImageWidth * 3);
  for (size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<uint8_t>(i * 7 + i / 97);
  ASSERT_TRUE(rt.push_frame({frame.data(), pkg::kImageWidth, pkg::kImageHeight, int64_t{pkg::kImageWidth} * 3,
                             sqhoi::PixelFormat::kRGB8}).ok());
  sqhoi::Result r;
  const sqhoi::Status s = rt.infer(&r);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(r.frames, 1);
  EXPECT_EQ(r.actions, pkg::kActions);
  EXPECT_GE(r.action, 0);
}

TEST(SQHOI_PACKAGE_SUITE, HeaderNamesThePlansTargetAndPackedBytes) {
  const sqhoi::Plan& p = pkg::plan();
  EXPECT_EQ(pkg::kTarget, p.target);
  EXPECT_STREQ(pkg::kTargetName, sqhoi::FindTarget(p.target)->name);
  int64_t bytes = 0;
  int32_t tensors = 0;
  for (int32_t i = 0; i < p.tensors.size; ++i)
    if (p.tensors[i].layout != sqhoi::WeightLayout::kPlain) bytes += p.tensors[i].bytes, ++tensors;
  EXPECT_EQ(pkg::kPackedWeightsBytes, bytes);
  EXPECT_EQ(pkg::kPackedWeightTensors, tensors);
  EXPECT_EQ(tensors > 0, p.target == sqhoi::Target::kX86Avx512Vnni);
}

TEST(SQHOI_PACKAGE_SUITE, HeaderConstantsMatchThePlan) {
  const sqhoi::Plan& p = pkg::plan();
  EXPECT_EQ(p.version, sqhoi::kPlanVersion);
  EXPECT_EQ(pkg::kArenaBytes, p.arena_bytes);
  EXPECT_EQ(pkg::kWeightsBytes, p.blob_bytes);
  EXPECT_EQ(pkg::kRingBytes, p.ring_slot_bytes * p.config.frames);
  EXPECT_EQ(pkg::kFrames, p.config.frames);
  EXPECT_EQ(pkg::kDModel, p.config.d_model);
  EXPECT_EQ(pkg::kFeatureQuant.scale, p.tensors[p.frame_output].q.scale);
  EXPECT_EQ(pkg::kActionLogitsQuant.zero_point, p.tensors[p.action_logits].q.zero_point);
  EXPECT_GE(pkg::kArenaBytes, pkg::kArenaLowerBound);
  EXPECT_LE(pkg::kArenaBytes, pkg::kArenaLowerBound + pkg::kArenaLowerBound / 10);  // within 10%
}

// FNV-1a 64 of a file's bytes (what sqhoi-codegen writes into kConfigHash).
uint64_t FileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) h = (h ^ static_cast<uint8_t>(c)) * 0x100000001b3ull;
  return h;
}

TEST(SQHOI_PACKAGE_SUITE, HeaderNamesTheClassesAndWhereThePackageCameFrom) {
  const sqhoi::codegen::Config config = sqhoi::codegen::LoadConfig(SQHOI_PACKAGE_CONFIG);
  ASSERT_EQ(static_cast<int32_t>(config.verbs.size()), pkg::kVerbs);
  ASSERT_EQ(static_cast<int32_t>(config.nouns.size()), pkg::kNouns);
  ASSERT_EQ(static_cast<int32_t>(config.actions.size()), pkg::kActions);
  for (int32_t v = 0; v < pkg::kVerbs; ++v) EXPECT_EQ(pkg::kVerbNames[v], config.verbs[v]);
  for (int32_t n = 0; n < pkg::kNouns; ++n) EXPECT_EQ(pkg::kNounNames[n], config.nouns[n]);
  for (int32_t a = 0; a < pkg::kActions; ++a) {
    const auto [verb, noun] = config.actions[a];
    EXPECT_EQ(pkg::kActionVerbNoun[a][0], verb);
    EXPECT_EQ(pkg::kActionVerbNoun[a][1], noun);
    EXPECT_EQ(pkg::kActionNames[a], config.verbs[verb] + " " + config.nouns[noun]);
    EXPECT_STREQ(sqhoi::ActionName(pkg::kInfo, a), pkg::kActionNames[a]);
    EXPECT_EQ(sqhoi::ActionVerb(pkg::kInfo, a), verb);
    EXPECT_EQ(sqhoi::ActionNoun(pkg::kInfo, a), noun);
  }
  EXPECT_STREQ(sqhoi::ActionName(pkg::kInfo, -1), "?");
  EXPECT_STREQ(sqhoi::ActionName(pkg::kInfo, pkg::kActions), "?");
  EXPECT_EQ(pkg::kConfigHash, FileHash(SQHOI_PACKAGE_CONFIG));
  EXPECT_NE(pkg::kCheckpointHash, 0u);
  EXPECT_STREQ(pkg::kConfigName, config.name.c_str());
  EXPECT_STRNE(pkg::kCodegenVersion, "");
  EXPECT_STRNE(pkg::kCalibrationSource, "");
  EXPECT_EQ(std::string(pkg::kCalibrationSource).find('/'), std::string::npos) << "no paths in the header";
  EXPECT_STREQ(pkg::kInfo.target, pkg::kTargetName);
  EXPECT_EQ(pkg::kInfo.actions, pkg::kActions);
}

TEST(SQHOI_PACKAGE_SUITE, BlobIsAlignedAndEveryTensorFitsItsRegion) {
  const sqhoi::Plan& p = pkg::plan();
  EXPECT_EQ(reinterpret_cast<uintptr_t>(p.blob) % 64, 0u);
  for (int32_t i = 0; i < p.tensors.size; ++i) {
    const sqhoi::TensorDesc& t = p.tensors[i];
    EXPECT_EQ(t.offset % sqhoi::kPlanAlignment, 0) << sqhoi::PlanName(p, t.name);
    EXPECT_EQ(t.bytes, t.shape.elements() * sqhoi::DTypeBytes(t.dtype)) << sqhoi::PlanName(p, t.name);
    EXPECT_LE(t.offset + t.bytes, t.region == sqhoi::Region::kArena ? p.arena_bytes : p.blob_bytes);
  }
}

TEST(SQHOI_PACKAGE_SUITE, WeightsAreTheQuantizedCheckpointNotZeros) {
  const sqhoi::Plan& p = pkg::plan();
  const sqhoi::TensorDesc& w = p.tensors[p.convs[0].weights];
  int nonzero = 0, extreme = 0;
  for (int64_t i = 0; i < w.bytes; ++i) {
    const auto v = static_cast<int8_t>(p.blob[w.offset + i]);
    nonzero += v != 0;
    extreme += v == 127 || v == -127;
    EXPECT_NE(v, -128);  // symmetric weights stay in [-127, 127]
  }
  EXPECT_GT(nonzero, w.bytes / 2);
  EXPECT_GE(extreme, w.shape.dims[0]);  // every output channel reaches its max
}

}  // namespace
