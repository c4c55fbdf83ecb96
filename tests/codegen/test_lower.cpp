// Lowering + emission on the tiny config: the plan's memory is sound (replayed
// dataflow), conv1 carries the folded normalization, emission is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "codegen/quantize/calibration.hpp"
#include "codegen/emit/emit.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "codegen/lower/lower.hpp"
#include "codegen/io/model_info.hpp"
#include "codegen/plan/plan_dataflow.hpp"
#include "codegen/sim/quant_sim.hpp"
#include "kernels/kernels.hpp"
#include "runtime/op_runner.hpp"
#include "runtime/runtime.hpp"
#include "runtime/plan_check.hpp"
#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

class LowerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The tiny config with d_model 64: token rows must start on 64-byte boundaries (views).
    std::string json = testing::TinyConfigJson();
    const std::string from = "\"d_model\": 16";
    json.replace(json.find(from), from.size(), "\"d_model\": 64");
    config_ = new Config(ParseConfig(json, "tiny64.json"));
    graph_ = new Graph(BuildGraph(*config_, testing::RandomCheckpoint(*config_, 3)));
    FloatExecutor executor(*graph_);
    auto source = OpenClipSource("synthetic:4:9", config_->frames, config_->image_size);
    obs_ = new Observations(Calibrate(executor, *source, nullptr));
  }
  static void TearDownTestSuite() {
    delete obs_;
    delete graph_;
    delete config_;
  }
  static Package LowerWith(ObserverKind kind, bool fuse_residuals = true, std::set<std::string> int16_streams = {},
                           std::set<std::string> int16_linears = {}, bool int16_backbone = false,
                           int32_t threads = 1, bool fuse_pools = true) {
    LowerOptions o;
    o.threads = threads;
    o.fuse_pools = fuse_pools;
    o.pool_stripe_bytes = 1024;  // the tiny stem (16x16x8 conv1) in stripes of a few rows
    o.int16_backbone = int16_backbone;
    o.int16_streams = std::move(int16_streams);
    o.int16_linears = std::move(int16_linears);
    o.fuse_residuals = fuse_residuals;
    o.name = "tiny";
    o.observer = kind;
    o.config = ToModelConfig(*config_);
    o.hand_model = LoadHandModel(std::string(SQHOI_SOURCE_DIR) + "/models/hand/hand_model.json");
    return Lower(*graph_, *obs_, o);
  }
  static Config* config_;
  static Graph* graph_;
  static Observations* obs_;
};
Config* LowerTest::config_ = nullptr;
Graph* LowerTest::graph_ = nullptr;
Observations* LowerTest::obs_ = nullptr;

TEST_F(LowerTest, EveryReadSeesItsProducersBytesForEveryObserver) {
  for (ObserverKind k : {ObserverKind::kMinMax, ObserverKind::kPercentile, ObserverKind::kMse}) {
    const Package p = LowerWith(k);
    const auto err = CheckPlanDataflow(p.View());
    EXPECT_FALSE(err.has_value()) << ObserverName(k) << ": " << *err;
    const sqhoi::Status valid = sqhoi::ValidatePlan(p.View());
    EXPECT_TRUE(valid.ok()) << valid.message << " expected " << valid.expected << " found " << valid.found;
    EXPECT_FALSE(VerifyPlan(p.lifetimes, p.memory).has_value());
    EXPECT_GE(p.arena_bytes, p.memory.lower_bound);
    EXPECT_LE(p.arena_bytes, p.memory.lower_bound * 11 / 10);
  }
}

TEST_F(LowerTest, ArenaTensorsAndBlobEntriesAre64ByteAligned) {
  const Package p = LowerWith(ObserverKind::kMinMax);
  for (const auto& t : p.tensors) EXPECT_EQ(t.offset % 64, 0) << p.names.data().c_str() + t.name;
  EXPECT_EQ(p.arena_bytes % 64, 0);
  EXPECT_EQ(p.ring_offset % 64, 0);
  EXPECT_EQ(p.blob.size() % 64, 0);
}

TEST_F(LowerTest, Conv1TakesRawPixelsWithNormalizedZeroAsPadding) {
  const Package p = LowerWith(ObserverKind::kMinMax);
  ASSERT_FALSE(p.convs.empty());
  const sqhoi::ConvOp& c = p.convs[0];
  EXPECT_EQ(c.input, p.frame_input);
  EXPECT_FLOAT_EQ(p.tensors[p.frame_input].q.scale, 1.0f / 255.0f);
  EXPECT_EQ(p.tensors[p.frame_input].q.zero_point, -128);
  ASSERT_GE(c.pad_values_offset, 0);
  for (int ch = 0; ch < 3; ++ch) {
    const auto pad = static_cast<int8_t>(p.blob.bytes()[static_cast<size_t>(c.pad_values_offset) + ch]);
    EXPECT_EQ(pad, std::lround(255.0 * config_->mean[ch]) - 128);
  }
  for (size_t i = 1; i < p.convs.size(); ++i) EXPECT_EQ(p.convs[i].pad_values_offset, -1);
}

TEST_F(LowerTest, ResidualAddsRunInPlaceAndTheArenaReusesMemory) {
  const Package p = LowerWith(ObserverKind::kMinMax);
  int in_place = 0;
  for (const auto& a : p.adds)
    if (p.tensors[a.output].offset == p.tensors[a.input1].offset && p.tensors[a.input1].region == sqhoi::Region::kArena)
      ++in_place;
  for (const auto& c : p.convs)  // fused residual convs over their residual
    if (c.residual != kNoTensor && p.tensors[c.output].offset == p.tensors[c.residual].offset) ++in_place;
  EXPECT_GT(in_place, 0);
  int64_t total = 0;
  for (const auto& t : p.lifetimes) total += t.bytes;
  EXPECT_LT(p.arena_bytes, total / 2);
}

// Every op output of a plan run by sqhoi::Runtime, by tensor name.
struct OpOutputs {
  std::map<std::string, std::vector<int8_t>> bytes;
  static void After(void* self, const sqhoi::Plan& plan, const sqhoi::Op& op, bool, const uint8_t* arena) {
    const int16_t out = OpOutput(plan, op);
    const sqhoi::TensorDesc& t = plan.tensors[out];
    const auto* q = reinterpret_cast<const int8_t*>(TensorBytes(plan, arena, out));
    auto& v = static_cast<OpOutputs*>(self)->bytes[PlanName(plan, t.name)];
    v.insert(v.end(), q, q + t.bytes);  // int8 or int16 alike
  }
};

OpOutputs RunFrames(const Package& package, const CalibrationClip& clip, int32_t size) {
  sqhoi::Plan plan = package.View();
  std::vector<uint8_t> blob(package.blob.bytes().begin(), package.blob.bytes().end());
  blob.resize(blob.size() + 64);
  std::vector<uint8_t> storage(static_cast<size_t>(plan.arena_bytes) + 64);
  const auto aligned = [](std::vector<uint8_t>& v) {
    return reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(v.data()) + 63) / 64 * 64);
  };
  uint8_t* b = aligned(blob);
  std::copy(package.blob.bytes().begin(), package.blob.bytes().end(), b);
  plan.blob = b;
  Runtime runtime;
  OpOutputs outputs;
  EXPECT_TRUE(runtime.Init(plan, aligned(storage), plan.arena_bytes).ok());
  runtime.set_observer({&OpOutputs::After, &outputs});
  const size_t frame_bytes = static_cast<size_t>(size) * size * 3;
  for (int32_t f = 0; f < clip.valid; ++f)
    EXPECT_TRUE(runtime.push_frame({clip.frames.data() + f * frame_bytes, size, size, int64_t{size} * 3}).ok());
  Result result;
  EXPECT_TRUE(runtime.infer(&result).ok());
  return outputs;
}

// The fused residual convs give the very bits of conv + Add: every op output
// of the fused plan equals the unfused plan's tensor of the same name, for
// the scalar reference and the best SIMD variant; only the conv outputs that
// fed an Add are gone. Fusing frees the conv output buffer.
TEST_F(LowerTest, FusedResidualConvsAreBitIdenticalToConvThenAdd) {
  const Package fused = LowerWith(ObserverKind::kMinMax, true), plain = LowerWith(ObserverKind::kMinMax, false);
  int residual_convs = 0;
  for (const auto& c : fused.convs) residual_convs += c.residual != kNoTensor;
  EXPECT_EQ(residual_convs, static_cast<int>(plain.adds.size() - fused.adds.size()));
  EXPECT_EQ(residual_convs, 5);  // one per BasicBlock: tiny backbone_blocks [2, 1, 1, 1]
  EXPECT_LE(fused.arena_bytes, plain.arena_bytes);
  EXPECT_FALSE(CheckPlanDataflow(fused.View()).has_value());
  const CalibrationClip clip = SyntheticClip(5, 1, config_->frames, config_->image_size);
  for (kernels::KernelVariant v : {kernels::KernelVariant::kScalar, kernels::BestKernelVariant()}) {
    ASSERT_TRUE(kernels::SetKernelVariant(v).ok());
    const OpOutputs a = RunFrames(fused, clip, config_->image_size), b = RunFrames(plain, clip, config_->image_size);
    EXPECT_EQ(a.bytes.size() + residual_convs, b.bytes.size());
    for (const auto& [name, bytes] : a.bytes) {
      const auto it = b.bytes.find(name);
      ASSERT_NE(it, b.bytes.end()) << name;
      EXPECT_TRUE(bytes == it->second) << name << " differs on " << kernels::KernelVariantName(v);
    }
  }
  kernels::ResetKernelVariant();
}

// The stem's conv + max pool as one streamed ConvOp gives the very bits of
// conv then MaxPool, int8 and 16x8, on the scalar reference and the best
// variant: every op output of the fused plan equals the unfused plan's tensor
// of that name; only the conv1 result is gone. (The arena it saves: the
// paper and edge package tests; this tiny model peaks elsewhere.)
TEST_F(LowerTest, FusedStemPoolIsBitIdenticalToConvThenMaxPool) {
  for (const bool int16_backbone : {false, true}) {
    const Package fused = LowerWith(ObserverKind::kMinMax, true, {}, {}, int16_backbone, 1, true);
    const Package plain = LowerWith(ObserverKind::kMinMax, true, {}, {}, int16_backbone, 1, false);
    ASSERT_EQ(plain.max_pools.size(), 1u);
    EXPECT_TRUE(fused.max_pools.empty());
    ASSERT_EQ(fused.convs.size(), plain.convs.size());
    const sqhoi::ConvOp& stem = fused.convs[0];
    EXPECT_EQ(stem.pool_kernel_h, 3);
    EXPECT_EQ(stem.pool_stride_h, 2);
    EXPECT_EQ(stem.pool_pad_top, 1);
    EXPECT_GE(stem.pool_stripe_rows, 1);
    EXPECT_EQ(std::string(fused.names.data().c_str() + fused.tensors[stem.output].name), "backbone.maxpool");
    EXPECT_TRUE(sqhoi::ValidatePlan(fused.View()).ok());
    EXPECT_FALSE(CheckPlanDataflow(fused.View()).has_value());
    const CalibrationClip clip = SyntheticClip(5, 1, config_->frames, config_->image_size);
    for (kernels::KernelVariant v : {kernels::KernelVariant::kScalar, kernels::BestKernelVariant()}) {
      ASSERT_TRUE(kernels::SetKernelVariant(v).ok());
      const OpOutputs a = RunFrames(fused, clip, config_->image_size), b = RunFrames(plain, clip, config_->image_size);
      EXPECT_EQ(a.bytes.size() + 1, b.bytes.size());
      EXPECT_EQ(a.bytes.count("backbone.conv1"), 0u);
      for (const auto& [name, bytes] : a.bytes) {
        const auto it = b.bytes.find(name);
        ASSERT_NE(it, b.bytes.end()) << name;
        EXPECT_TRUE(bytes == it->second) << name << " differs on " << kernels::KernelVariantName(v)
                                         << (int16_backbone ? " (16x8)" : "");
      }
    }
  }
  kernels::ResetKernelVariant();
}

TEST_F(LowerTest, ThePlanHasTheRuntimesInputsAndOutputs) {
  const Package p = LowerWith(ObserverKind::kMinMax);
  const sqhoi::Plan plan = p.View();
  EXPECT_EQ(plan.tensors[plan.clip_input].shape, MakeShape(config_->frames, config_->d_model));
  EXPECT_EQ(plan.tensors[plan.frame_output].shape.elements(), config_->d_model);
  EXPECT_EQ(plan.tensors[plan.clip_input].q.scale, plan.tensors[plan.frame_output].q.scale);
  EXPECT_EQ(plan.tensors[plan.action_logits].shape.elements(), static_cast<int64_t>(config_->actions.size()));
  EXPECT_EQ(plan.tensors[plan.theta_raw].shape.elements(), 11);
  EXPECT_EQ(plan.tensors[plan.hand_params].shape.elements(), int64_t{config_->frames} * 2 * 61);
  EXPECT_EQ(plan.ring_slot_bytes, 64);  // d = 64 int8
  EXPECT_EQ(plan.config.segments, config_->frames / config_->window);
}

TEST_F(LowerTest, DataflowCheckCatchesAClobberedLiveTensor) {
  Package p = LowerWith(ObserverKind::kMinMax);
  // Move the appearance encoder's first LayerNorm output onto the clip input, still live.
  const auto& ln = p.layer_norms.at(0);
  p.tensors[ln.output].offset = p.tensors[p.clip_input].offset;
  const auto err = CheckPlanDataflow(p.View());
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("clip.features"), std::string::npos) << *err;
}

TEST_F(LowerTest, RenderingIsDeterministic) {
  const Package a = LowerWith(ObserverKind::kMse);
  const Package b = LowerWith(ObserverKind::kMse);
  EXPECT_EQ(RenderPackage(a, {}), RenderPackage(b, {}));
}

// The int8 plan run by sqhoi::Runtime tracks the float reference end to end.
// Thresholds: measured on this tiny random model (29 dB noun logits .. 43 dB
// the stem), minus a 9 dB margin; a wrong scale or requantizer anywhere drops
// SQNR to about 0 dB.
TEST_F(LowerTest, QuantizedSimulationTracksTheFloatReference) {
  const Package p = LowerWith(ObserverKind::kMinMax);
  FloatExecutor executor(*graph_);
  auto source = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const auto errors = SimulateQuantized(p, executor, *source, 2);
  for (const char* name : {"backbone.maxpool", "clip.features", "app_encoder.out", "action_logits", "verb_logits",
                           "noun_logits", "theta"}) {
    if (std::string(name) == "clip.features") continue;  // written by the runtime, not an op
    const auto it = errors.find(name);
    ASSERT_NE(it, errors.end()) << name;
    RecordProperty(name, std::to_string(it->second.sqnr_db));
    EXPECT_GT(it->second.sqnr_db, 20.0) << name;
    EXPECT_GT(it->second.cosine, 0.99) << name;
  }
}

// --int16-streams all: exactly the pre-LN residual streams become int16 (the
// encoders' input concats and every sublayer's residual add), symmetric; the
// LayerNorms read them; --int16-linears widens the hand head. The plan passes
// ValidatePlan and the replayed dataflow check.
TEST_F(LowerTest, Int16StreamsWidenExactlyTheResidualStreams) {
  const std::set<std::string> all(TemporalModules().begin(), TemporalModules().end());
  const Package p = LowerWith(ObserverKind::kMinMax, true, all, {"hand_mlp.fc3", "theta_raw"});
  const sqhoi::Status valid = sqhoi::ValidatePlan(p.View());
  ASSERT_TRUE(valid.ok()) << valid.message;
  EXPECT_FALSE(CheckPlanDataflow(p.View()).has_value());
  std::set<std::string> wide, expected{"app_encoder.input", "hand_encoder.input", "hand_mlp.fc3", "hand_params",
                                       "theta_raw"};
  for (const std::string& m : TemporalModules())
    for (int32_t i = 0; i < config_->layers; ++i) {
      const std::string layer = m + ".layers." + std::to_string(i);
      expected.insert({layer + ".residual1", layer + ".out"});
      if (m.find("decoder") != std::string::npos) expected.insert(layer + ".residual2");
    }
  for (size_t t = 0; t < p.tensors.size(); ++t) {
    if (p.tensors[t].dtype != sqhoi::DType::kInt16) continue;
    wide.insert(p.facts[t].name);
    EXPECT_EQ(p.tensors[t].q.zero_point, 0) << p.facts[t].name;
  }
  EXPECT_EQ(wide, expected);
  // Pre-LN: every norm reads a stream, int16 but where a decoder's stream starts
  // from an int8 tensor (the learned queries, x_geo).
  for (const auto& ln : p.layer_norms) {
    const std::string& name = p.facts[ln.output].name;
    EXPECT_EQ(p.tensors[ln.output].dtype, sqhoi::DType::kInt8) << name;
    const bool starts_from_int8 = name == "geo_decoder.layers.0.norm1" || name == "inter_decoder.layers.0.norm1";
    EXPECT_EQ(p.tensors[ln.input].dtype, starts_from_int8 ? sqhoi::DType::kInt8 : sqhoi::DType::kInt16) << name;
  }
  // Only the stream modules change: the same plan with one module keeps the others int8.
  const Package app = LowerWith(ObserverKind::kMinMax, true, {"app_encoder"});
  for (size_t t = 0; t < app.tensors.size(); ++t) {
    if (app.tensors[t].dtype == sqhoi::DType::kInt16) {
      EXPECT_EQ(app.facts[t].name.rfind("app_encoder.", 0), 0u) << app.facts[t].name;
    }
  }
}

// The widened plan, run by sqhoi::Runtime, tracks the float reference at least
// as well as the int8 plan (a wrong int16 scale or add order would drop it to
// about 0 dB), and its int16 tensors are compared too.
TEST_F(LowerTest, Int16StreamsTrackTheFloatReferenceAtLeastAsWellAsInt8) {
  const std::set<std::string> all(TemporalModules().begin(), TemporalModules().end());
  FloatExecutor executor(*graph_);
  auto source = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const auto narrow = SimulateQuantized(LowerWith(ObserverKind::kMinMax), executor, *source, 2);
  auto source2 = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const auto wide =
      SimulateQuantized(LowerWith(ObserverKind::kMinMax, true, all, {"hand_mlp.fc3", "theta_raw"}), executor, *source2, 2);
  for (const char* name : {"app_encoder.layers.0.residual1", "hand_encoder.input", "hand_mlp.fc3", "app_encoder.out",
                           "action_logits", "verb_logits", "noun_logits", "theta_raw", "theta"}) {
    const auto w = wide.find(name), n = narrow.find(name);
    ASSERT_NE(w, wide.end()) << name;
    ASSERT_NE(n, narrow.end()) << name;
    RecordProperty(name, std::to_string(n->second.sqnr_db) + " -> " + std::to_string(w->second.sqnr_db));
    EXPECT_GT(w->second.sqnr_db, 20.0) << name;
    EXPECT_GT(w->second.sqnr_db, n->second.sqnr_db - 1.0) << name;
  }
}

// Runs one synthetic clip through `p` with the scalar kernels and with the best
// SIMD variant and expects every op output to have the same bytes; returns the
// scalar run's outputs.
OpOutputs ExpectSameBitsOnScalarAndBestVariant(const Package& p, const Config& config) {
  const CalibrationClip clip = SyntheticClip(6, 1, config.frames, config.image_size);
  EXPECT_TRUE(kernels::SetKernelVariant(kernels::KernelVariant::kScalar).ok());
  const OpOutputs scalar = RunFrames(p, clip, config.image_size);
  EXPECT_TRUE(kernels::SetKernelVariant(kernels::BestKernelVariant()).ok());
  const OpOutputs best = RunFrames(p, clip, config.image_size);
  kernels::ResetKernelVariant();
  for (const auto& [name, bytes] : scalar.bytes) EXPECT_TRUE(bytes == best.bytes.at(name)) << name;
  return scalar;
}

// The widened plan gives the same bits with the scalar kernels and the best
// SIMD variant (the int16 LayerNorm input has an AVX-512 path).
TEST_F(LowerTest, Int16StreamsAreBitIdenticalAcrossKernelVariants) {
  const std::set<std::string> all(TemporalModules().begin(), TemporalModules().end());
  const Package p = LowerWith(ObserverKind::kMinMax, true, all, {"hand_mlp.fc3", "theta_raw"});
  const OpOutputs scalar = ExpectSameBitsOnScalarAndBestVariant(p, *config_);
  ASSERT_TRUE(scalar.bytes.count("app_encoder.layers.0.residual1"));
  EXPECT_EQ(scalar.bytes.at("app_encoder.layers.0.residual1").size(), size_t{2} * config_->d_model * (config_->frames + 1));
}

// A serial ParallelFor that counts the kernel calls split into tasks.
struct CountingParallelFor {
  int32_t most_tasks = 0, splits = 0;
  static void Run(void* ctx, int32_t tasks, void (*task)(void*, int32_t), void* arg) {
    auto* self = static_cast<CountingParallelFor*>(ctx);
    self->most_tasks = std::max(self->most_tasks, tasks);
    ++self->splits;
    for (int32_t i = 0; i < tasks; ++i) task(arg, i);
  }
};

// LowerOptions::threads (--threads N) plans each conv's scratch for N tasks,
// so a ParallelFor of 2 threads splits the convs in two (a package planned
// for one task splits only where its scratch, the max over the variants,
// happens to hold two of the active variant's slices). Same bits either way.
// Other ops keep one task's scratch.
TEST_F(LowerTest, ThreadsPlanConvScratchForThatManyTasks) {
  const Package one = LowerWith(ObserverKind::kMinMax, true, {}, {}, false, 1);
  const Package two = LowerWith(ObserverKind::kMinMax, true, {}, {}, false, 2);
  ASSERT_EQ(one.frame_ops.size(), two.frame_ops.size());
  int convs_with_scratch = 0;
  for (size_t i = 0; i < one.frame_ops.size(); ++i) {
    const sqhoi::Op &a = one.frame_ops[i], &b = two.frame_ops[i];
    if (a.scratch == kNoTensor) {
      EXPECT_EQ(b.scratch, kNoTensor);
      continue;
    }
    const int64_t bytes1 = one.tensors[a.scratch].bytes, bytes2 = two.tensors[b.scratch].bytes;
    if (a.kind == sqhoi::OpKind::kConv && one.convs[a.index].pool_kernel_h != 0) {
      EXPECT_GT(bytes2, bytes1) << one.facts[a.scratch].name;  // stripe rows + 2 conv slices (exact: kernel tests)
      ++convs_with_scratch;
    } else if (a.kind == sqhoi::OpKind::kConv) {
      EXPECT_EQ(bytes2, 2 * kernels::RoundUpScratch(bytes1)) << one.facts[a.scratch].name;
      ++convs_with_scratch;
    } else {
      EXPECT_EQ(bytes2, bytes1) << one.facts[a.scratch].name;
    }
  }
  if (kernels::BestKernelVariant() == kernels::KernelVariant::kScalar) GTEST_SKIP() << "the reference needs no scratch";
  EXPECT_GT(convs_with_scratch, 0);
  EXPECT_GE(two.arena_bytes, one.arena_bytes);

  const Config& config = *config_;
  const CalibrationClip clip = SyntheticClip(5, 0, config.frames, config.image_size);
  const int32_t size = config.image_size;
  const ImageView image{clip.frames.data(), size, size, int64_t{size} * 3};
  std::vector<int8_t> features[2];
  int32_t most_tasks[2] = {0, 0}, splits[2] = {0, 0};
  const Package* packages[2] = {&one, &two};
  for (int k = 0; k < 2; ++k) {
    sqhoi::Plan plan = packages[k]->View();
    const auto aligned = [](std::vector<uint8_t>& v) {
      return reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(v.data()) + 63) / 64 * 64);
    };
    const std::vector<uint8_t>& bytes = packages[k]->blob.bytes();
    std::vector<uint8_t> blob(bytes.size() + 64), storage(static_cast<size_t>(plan.arena_bytes) + 64);
    std::copy(bytes.begin(), bytes.end(), aligned(blob));
    plan.blob = aligned(blob);
    uint8_t* arena = aligned(storage);
    Runtime rt;
    const Status init = rt.Init(plan, arena, plan.arena_bytes);
    ASSERT_TRUE(init.ok()) << init.message;
    CountingParallelFor counter;
    rt.set_parallel_for({CountingParallelFor::Run, &counter, 2});
    features[k].resize(static_cast<size_t>(config.d_model));
    ASSERT_TRUE(rt.run_frame(image, features[k].data()).ok());
    most_tasks[k] = counter.most_tasks;
    splits[k] = counter.splits;
  }
  EXPECT_EQ(most_tasks[1], 2);
  EXPECT_GE(splits[1], splits[0]);
  EXPECT_GT(splits[1], 0) << "a package planned for two tasks split no conv";
  EXPECT_EQ(features[0], features[1]);
}

// --int16-backbone: every backbone activation after the int8 frame is int16
// (symmetric), the mean writes the int8 frame features, the temporal modules
// are untouched; the plan validates and replays soundly.
TEST_F(LowerTest, Int16BackboneWidensExactlyTheBackboneActivations) {
  const Package p = LowerWith(ObserverKind::kMinMax, true, {}, {}, true);
  const sqhoi::Status valid = sqhoi::ValidatePlan(p.View());
  ASSERT_TRUE(valid.ok()) << valid.message;
  EXPECT_FALSE(CheckPlanDataflow(p.View()).has_value());
  EXPECT_EQ(p.tensors[p.frame_input].dtype, sqhoi::DType::kInt8);
  EXPECT_EQ(p.tensors[p.frame_output].dtype, sqhoi::DType::kInt8);
  ASSERT_FALSE(p.convs.empty());
  for (const auto& c : p.convs) {
    const std::string& name = p.facts[c.output].name;
    EXPECT_EQ(p.tensors[c.output].dtype, sqhoi::DType::kInt16) << name;
    EXPECT_EQ(p.tensors[c.output].q.zero_point, 0) << name;
    EXPECT_EQ(p.tensors[c.input].dtype, c.input == p.frame_input ? sqhoi::DType::kInt8 : sqhoi::DType::kInt16) << name;
    EXPECT_GE(c.act.min, -32768) << name;
    EXPECT_EQ(c.act.max, 32767) << name;
    if (c.residual != kNoTensor) EXPECT_EQ(c.residual_left_shift, 15) << name;
  }
  for (const auto& m : p.max_pools) EXPECT_EQ(p.tensors[m.output].dtype, sqhoi::DType::kInt16);
  for (size_t t = 0; t < p.tensors.size(); ++t)
    if (p.tensors[t].dtype == sqhoi::DType::kInt16 && p.tensors[t].region == sqhoi::Region::kArena)
      EXPECT_EQ(p.facts[t].name.rfind("backbone.", 0), 0u) << p.facts[t].name;
}

// The 16x8 backbone, run by sqhoi::Runtime, tracks the float backbone better
// than int8 (a wrong int16 scale or residual shift would drop it far below),
// and its plan gives the same bits on the scalar kernels and the best variant.
TEST_F(LowerTest, Int16BackboneTracksTheFloatReferenceBetterThanInt8AndIsBitIdenticalAcrossVariants) {
  FloatExecutor executor(*graph_);
  auto source = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const auto narrow = SimulateQuantized(LowerWith(ObserverKind::kMinMax), executor, *source, 2);
  auto source2 = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const Package p = LowerWith(ObserverKind::kMinMax, true, {}, {}, true);
  const auto wide = SimulateQuantized(p, executor, *source2, 2);
  // conv1 reads the int8 frame with int8 weights, whose rounding dominates there
  // (measured +2.3 dB); deeper tensors accumulate the int8 activation error.
  for (const char* name : {"backbone.maxpool", "backbone.layer1.0", "backbone.layer2.0", "backbone.features"}) {
    const auto w = wide.find(name), n = narrow.find(name);
    ASSERT_NE(w, wide.end()) << name;
    ASSERT_NE(n, narrow.end()) << name;
    RecordProperty(name, std::to_string(n->second.sqnr_db) + " -> " + std::to_string(w->second.sqnr_db));
    EXPECT_GT(w->second.sqnr_db, n->second.sqnr_db + (std::string(name) == "backbone.maxpool" ? 1.0 : 3.0)) << name;
  }
  const OpOutputs scalar = ExpectSameBitsOnScalarAndBestVariant(p, *config_);
  ASSERT_TRUE(scalar.bytes.count("backbone.maxpool"));
}

// ValidatePlan's 16x8 rules: int16 conv tensors are symmetric, a fused residual
// has the output's type, max pool keeps its input's type.
TEST_F(LowerTest, ValidatePlanRejectsMalformed16x8Convs) {
  // The max pool unfused: its output is then the int16 input of a conv that no earlier op writes.
  const Package good = LowerWith(ObserverKind::kMinMax, true, {}, {}, true, 1, false);
  const auto rejects = [](Package p, const char* what) {
    const sqhoi::Status s = sqhoi::ValidatePlan(p.View());
    ASSERT_FALSE(s.ok()) << what;
    EXPECT_NE(std::string(s.message).find(what), std::string::npos) << s.message;
  };
  size_t in16 = 0, with_residual = 0;
  while (good.tensors[good.convs[in16].input].dtype != sqhoi::DType::kInt16) ++in16;
  while (good.convs[with_residual].residual == kNoTensor) ++with_residual;
  Package p = good;
  p.tensors[p.convs[in16].input].q.zero_point = 3;
  rejects(p, "int16 input needs zero point 0");
  p = good;
  p.tensors[p.convs[in16].output].q.zero_point = 3;
  rejects(p, "int16 output needs zero point 0");
  p = good;
  p.convs[with_residual].conv_zero_point = 5;
  rejects(p, "conv_zero_point");
  p = good;
  ASSERT_FALSE(p.max_pools.empty());
  p.tensors[p.max_pools[0].output].dtype = sqhoi::DType::kInt8;
  p.tensors[p.max_pools[0].output].bytes /= 2;
  rejects(p, "wrong dtype");
}

TEST_F(LowerTest, Int16BackboneWithoutFusedResidualsIsAClearError) {
  try {
    LowerWith(ObserverKind::kMinMax, false, {}, {}, true);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--int16-backbone needs fused residuals"), std::string::npos) << e.what();
  }
}

// A 16x8 backbone without feat_proj (backbone width = d_model): the frame
// features themselves are int16, so are the ring, the clip input and the
// memory + PE sum; the temporal Linears read them as int16. The streaming
// path (push_frame + infer) and the offline path (run_frame + infer_clip,
// int16 overloads) give the same result; the int8 overloads refuse.
TEST(LowerInt16Features, RingAndClipInputAreInt16AndBothRuntimePathsAgree) {
  std::string json = testing::TinyConfigJson();
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"\"d_model\": 16", "\"d_model\": 64"},
                                 {"[4, 8, 8, 12]", "[4, 8, 8, 64]"}})
    json.replace(json.find(from), from.size(), to);
  const Config config = ParseConfig(json, "tiny64_no_proj.json");
  ASSERT_FALSE(config.has_feat_proj());
  const Graph graph = BuildGraph(config, testing::RandomCheckpoint(config, 5));
  FloatExecutor executor(graph);
  auto source = OpenClipSource("synthetic:3:9", config.frames, config.image_size);
  const Observations obs = Calibrate(executor, *source, nullptr);
  LowerOptions o;
  o.name = "tiny";
  o.config = ToModelConfig(config);
  o.hand_model = LoadHandModel(std::string(SQHOI_SOURCE_DIR) + "/models/hand/hand_model.json");
  o.int16_backbone = true;
  const Package p = Lower(graph, obs, o);
  const sqhoi::Status valid = sqhoi::ValidatePlan(p.View());
  ASSERT_TRUE(valid.ok()) << valid.message;
  EXPECT_FALSE(CheckPlanDataflow(p.View()).has_value());
  EXPECT_EQ(p.tensors[p.frame_output].dtype, sqhoi::DType::kInt16);
  EXPECT_EQ(p.tensors[p.clip_input].dtype, sqhoi::DType::kInt16);
  EXPECT_GE(p.ring_slot_bytes, 2 * config.d_model);
  bool int16_linear_input = false;
  for (const auto& l : p.linears) int16_linear_input |= p.tensors[l.input].dtype == sqhoi::DType::kInt16;
  EXPECT_TRUE(int16_linear_input);
  for (size_t t = 0; t < p.tensors.size(); ++t)
    if (p.facts[t].name == "geo_decoder.memory_pe") EXPECT_EQ(p.tensors[t].dtype, sqhoi::DType::kInt16);

  sqhoi::Plan plan = p.View();
  std::vector<uint8_t> blob(p.blob.bytes().size() + 64), arena(static_cast<size_t>(plan.arena_bytes) + 64);
  const auto aligned = [](std::vector<uint8_t>& v) {
    return reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(v.data()) + 63) / 64 * 64);
  };
  std::copy(p.blob.bytes().begin(), p.blob.bytes().end(), aligned(blob));
  plan.blob = aligned(blob);
  Runtime rt;
  ASSERT_TRUE(rt.Init(plan, aligned(arena), plan.arena_bytes).ok());
  ASSERT_EQ(rt.feature_dtype(), sqhoi::DType::kInt16);
  const CalibrationClip clip = SyntheticClip(6, 1, config.frames, config.image_size);
  const int32_t size = config.image_size;
  const size_t frame_bytes = static_cast<size_t>(size) * size * 3;
  const auto image = [&](int32_t f) {
    return ImageView{clip.frames.data() + f * frame_bytes, size, size, int64_t{size} * 3};
  };
  std::vector<int16_t> features(static_cast<size_t>(config.frames) * config.d_model);
  int8_t narrow[64];
  EXPECT_EQ(rt.run_frame(image(0), narrow).code, StatusCode::kInvalidArgument);
  for (int32_t f = 0; f < clip.valid; ++f)
    ASSERT_TRUE(rt.run_frame(image(f), features.data() + static_cast<size_t>(f) * config.d_model).ok());
  Result offline;
  ASSERT_TRUE(rt.infer_clip(features.data(), clip.valid, &offline).ok());
  Result refused;
  EXPECT_EQ(rt.infer_clip(reinterpret_cast<const int8_t*>(features.data()), clip.valid, &refused).code,
            StatusCode::kInvalidArgument);
  ASSERT_TRUE(rt.reset().ok());
  for (int32_t f = 0; f < clip.valid; ++f) ASSERT_TRUE(rt.push_frame(image(f)).ok());
  Result streamed;
  ASSERT_TRUE(rt.infer(&streamed).ok());
  for (int32_t i = 0; i < o.config.actions; ++i) EXPECT_EQ(offline.action_logits[i], streamed.action_logits[i]) << i;
  for (int i = 0; i < sqhoi::kThetaSize; ++i) EXPECT_EQ(offline.theta_raw[i], streamed.theta_raw[i]) << i;

  // Against the float graph: the int16 features track it better than int8 ones.
  auto replay = OpenClipSource("synthetic:2:9", config.frames, config.image_size);
  const auto wide = SimulateQuantized(p, executor, *replay, 2);
  o.int16_backbone = false;
  auto replay2 = OpenClipSource("synthetic:2:9", config.frames, config.image_size);
  const auto narrow_errors = SimulateQuantized(Lower(graph, obs, o), executor, *replay2, 2);
  ASSERT_TRUE(wide.count("backbone.features") && narrow_errors.count("backbone.features"));
  EXPECT_GT(wide.at("backbone.features").sqnr_db, narrow_errors.at("backbone.features").sqnr_db + 3.0);
}

// Split token rows (GraphOptions): the token row and the other rows of each
// encoder stream get their own scales; the per-part LayerNorm outputs take the
// joining concat's params (the concat is a copy). The plan validates, replays
// soundly, gives the same bits on every variant and tracks the float graph.
TEST_F(LowerTest, SplitTokenRowsQuantizeTheTokenStreamOnItsOwn) {
  GraphOptions split;
  split.split_token_rows = true;
  const Graph g = BuildGraph(*config_, testing::RandomCheckpoint(*config_, 3), split);
  FloatExecutor executor(g);
  auto source = OpenClipSource("synthetic:4:9", config_->frames, config_->image_size);
  const Observations obs = Calibrate(executor, *source, nullptr);
  LowerOptions o;
  o.name = "tiny_split";
  o.config = ToModelConfig(*config_);
  o.hand_model = LoadHandModel(std::string(SQHOI_SOURCE_DIR) + "/models/hand/hand_model.json");
  o.int16_streams = {TemporalModules().begin(), TemporalModules().end()};
  const Package p = Lower(g, obs, o);
  ASSERT_TRUE(sqhoi::ValidatePlan(p.View()).ok());
  EXPECT_FALSE(CheckPlanDataflow(p.View()).has_value());
  std::map<std::string, sqhoi::TensorDesc> by_name;
  for (size_t t = 0; t < p.tensors.size(); ++t) by_name[p.facts[t].name] = p.tensors[t];
  const sqhoi::TensorDesc &token = by_name.at("app_encoder.layers.0.residual1.token"),
                          &rows = by_name.at("app_encoder.layers.0.residual1.rows");
  EXPECT_EQ(token.dtype, sqhoi::DType::kInt16);
  EXPECT_EQ(rows.dtype, sqhoi::DType::kInt16);
  EXPECT_NE(token.q.scale, rows.q.scale);
  for (const auto& c : p.concats) {
    const std::string& name = p.facts[c.output].name;
    if (name != "app_encoder.layers.0.norm1" && name != "hand_encoder.layers.1.norm2") continue;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(p.tensors[c.inputs[i]].q.scale, p.tensors[c.output].q.scale) << name;
      EXPECT_EQ(p.tensors[c.inputs[i]].q.zero_point, p.tensors[c.output].q.zero_point) << name;
    }
  }
  auto replay = OpenClipSource("synthetic:2:9", config_->frames, config_->image_size);
  const auto errors = SimulateQuantized(p, executor, *replay, 2);
  for (const char* name : {"app_encoder.layers.0.residual1.token", "x_app", "action_logits", "verb_logits",
                           "noun_logits"}) {
    ASSERT_TRUE(errors.count(name)) << name;
    EXPECT_GT(errors.at(name).sqnr_db, 20.0) << name;
  }
  ExpectSameBitsOnScalarAndBestVariant(p, *config_);
}

TEST_F(LowerTest, UnknownInt16ModuleOrLinearIsAClearError) {
  for (const auto& [streams, linears, what] :
       {std::tuple<std::set<std::string>, std::set<std::string>, std::string>{{"app_decoder"}, {}, "app_decoder"},
        {{}, {"app_encoder.out"}, "app_encoder.out"}}) {
    try {
      LowerWith(ObserverKind::kMinMax, true, streams, linears);
      FAIL() << "expected an error for " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + what + "'"), std::string::npos) << e.what();
    }
  }
}

TEST_F(LowerTest, MissingCalibrationIsAClearError) {
  Observations partial = *obs_;
  partial.erase("app_encoder.out");
  LowerOptions o;
  o.config = ToModelConfig(*config_);
  try {
    Lower(*graph_, partial, o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("app_encoder.out"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sqhoi::codegen
