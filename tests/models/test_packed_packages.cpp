// A package built for x86-avx512vnni (sqhoi-codegen --target: every conv /
// linear with an int8 input has its weights in the VNNI packed layout)
// against the portable package of the same checkpoint and calibration
// (tests/models/CMakeLists.txt pairs them): the packed weights replace the
// plain ones (each is PackConv2dFilter of the portable weights; the blob is
// not doubled), the runtime needs no buffer besides the arena, and every
// frame feature and clip output is bit-identical. Runs that need VNNI skip
// with the reason on a CPU without it, where Init must refuse the package.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include SQHOI_PORTABLE_HEADER
#include SQHOI_PACKED_HEADER
#include "runtime/op_runner.hpp"
#include "runtime/plan_check.hpp"
#include "runtime/target.hpp"
#include "tests/models/package_helpers.hpp"
#include "tests/runtime/heap_counter.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi {
namespace {

using namespace sqhoi::testing;
namespace portable = SQHOI_PORTABLE_NS;
namespace packed = SQHOI_PACKED_NS;

bool CpuRunsPacked() { return kernels::KernelVariantSupported(FindTarget(packed::kTarget)->isa); }
constexpr const char* kNoVnni = "this CPU lacks AVX-512 VNNI: the x86-avx512vnni package cannot run here";

tools::Clip TestClip(uint32_t seed) {
  const ModelConfig& c = portable::plan().config;
  return tools::SyntheticClip(seed, c.frames, c.image_height, c.image_width, c.frames);
}

// The input of the conv or linear whose weights are tensor `w` (kNoTensor: none).
int16_t InputOfWeights(const Plan& p, int16_t w) {
  for (int32_t i = 0; i < p.convs.size; ++i)
    if (p.convs[i].weights == w) return p.convs[i].input;
  for (int32_t i = 0; i < p.linears.size; ++i)
    if (p.linears[i].weights == w) return p.linears[i].input;
  return kNoTensor;
}

TEST(SQHOI_PACKED_SUITE, HeaderNamesTheTargetAndThePackedBytes) {
  const Plan& p = packed::plan();
  EXPECT_EQ(packed::kTarget, Target::kX86Avx512Vnni);
  EXPECT_STREQ(packed::kTargetName, "x86-avx512vnni");
  EXPECT_EQ(p.target, packed::kTarget);
  EXPECT_EQ(portable::kTarget, Target::kPortable);
  EXPECT_EQ(portable::plan().target, Target::kPortable);
  EXPECT_EQ(portable::kPackedWeightsBytes, 0);
  int64_t bytes = 0, tensors = 0;
  for (int32_t i = 0; i < p.tensors.size; ++i)
    if (p.tensors[i].layout != WeightLayout::kPlain) bytes += p.tensors[i].bytes, ++tensors;
  EXPECT_GT(tensors, 0);
  EXPECT_EQ(packed::kPackedWeightTensors, tensors);
  EXPECT_EQ(packed::kPackedWeightsBytes, bytes);
  const Status s = ValidatePlan(p);
  EXPECT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
}

// Same tensors and ops as the portable package; each int8-input conv / linear
// weight is PackConv2dFilter of the portable weights, bias and input zero
// point, every other tensor is the same bytes; the blob grows only by the
// layout's padding and bias_corr, never by a second copy.
TEST(SQHOI_PACKED_SUITE, PackedWeightsReplaceThePlainOnes) {
  const Plan &a = portable::plan(), &b = packed::plan();
  ASSERT_EQ(a.tensors.size, b.tensors.size);
  ASSERT_EQ(a.convs.size, b.convs.size);
  ASSERT_EQ(a.linears.size, b.linears.size);
  int64_t plain_of_packed = 0, packed_bytes = 0;
  for (int16_t i = 0; i < a.tensors.size; ++i) {
    const TensorDesc &ta = a.tensors[i], &tb = b.tensors[i];
    ASSERT_EQ(ta.layout, WeightLayout::kPlain);
    ASSERT_EQ(ta.region, tb.region) << PlanName(a, ta.name);
    // Arena tensors: an op's scratch may differ (a packed int16 head needs the packed microkernel's).
    if (ta.region == Region::kArena) {
      ASSERT_EQ(tb.layout, WeightLayout::kPlain);
      continue;
    }
    ASSERT_TRUE(ta.shape == tb.shape) << PlanName(a, ta.name);
    const int16_t input = InputOfWeights(a, i);
    const bool int8_op = input != kNoTensor && a.tensors[input].dtype == DType::kInt8;
    if (!int8_op || ta.region != Region::kBlob) {
      ASSERT_EQ(tb.layout, WeightLayout::kPlain) << PlanName(b, tb.name);
      ASSERT_EQ(ta.bytes, tb.bytes);
      if (ta.region == Region::kBlob)
        ASSERT_EQ(std::memcmp(a.blob + ta.offset, b.blob + tb.offset, static_cast<size_t>(ta.bytes)), 0)
            << PlanName(a, ta.name);
      continue;
    }
    ASSERT_EQ(tb.layout, WeightLayout::kVnni16x4) << PlanName(b, tb.name) << " (int8-input weights)";
    int16_t bias = kNoTensor;
    for (int32_t c = 0; c < a.convs.size; ++c)
      if (a.convs[c].weights == i) bias = a.convs[c].bias;
    for (int32_t l = 0; l < a.linears.size; ++l)
      if (a.linears[l].weights == i) bias = a.linears[l].bias;
    const Shape filter = WeightsAsFilter(ta.shape);
    std::vector<uint8_t> storage(static_cast<size_t>(tb.bytes) + 64);
    uint8_t* aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
    kernels::PackedConv2dFilter view;
    const TensorView<const int32_t> bias_view{
        bias == kNoTensor ? nullptr : reinterpret_cast<const int32_t*>(a.blob + a.tensors[bias].offset),
        MakeShape(filter[0])};
    ASSERT_TRUE(kernels::PackConv2dFilter(kernels::KernelVariant::kAvx512Vnni,
                                          {reinterpret_cast<const int8_t*>(a.blob + ta.offset), filter}, bias_view,
                                          a.tensors[input].q.zero_point, aligned, tb.bytes, &view)
                    .ok());
    ASSERT_EQ(std::memcmp(aligned, b.blob + tb.offset, static_cast<size_t>(tb.bytes)), 0) << PlanName(b, tb.name);
    plain_of_packed += ta.bytes, packed_bytes += tb.bytes;
  }
  EXPECT_GT(packed_bytes, 0);
  // Every blob entry is padded to 64 bytes: at most 63 bytes each either way.
  const int64_t tensors = static_cast<int64_t>(packed::kPackedWeightTensors);
  EXPECT_LE(b.blob_bytes, a.blob_bytes - plain_of_packed + packed_bytes + 64 * tensors);
  EXPECT_GE(b.blob_bytes, a.blob_bytes - plain_of_packed + packed_bytes - 64 * tensors);
  EXPECT_LT(b.blob_bytes, a.blob_bytes + plain_of_packed / 4) << "the packed weights must not double the blob";
}

// Where the CPU lacks VNNI Init refuses the package with the target's
// message; where it has it Init succeeds (no other buffer to provide).
TEST(SQHOI_PACKED_SUITE, InitChecksTheTargetsIsa) {
  const Plan& p = packed::plan();
  Arena arena(p.arena_bytes);
  Runtime rt;
  const Status s = rt.Init(p, arena.data, p.arena_bytes);
  if (CpuRunsPacked()) {
    EXPECT_TRUE(s.ok()) << s.message;
  } else {
    EXPECT_EQ(s.code, StatusCode::kUnsupported);
    EXPECT_STREQ(s.message, FindTarget(Target::kX86Avx512Vnni)->unsupported_message);
  }
}

// Streams T + 2 frames through both packages (the packed one on 3 threads):
// run_frame features on every frame and the final infer are bit-identical.
template <typename Feature>
void ExpectBitIdenticalToPortable(int frames, int threads) {
  const Plan &a = portable::plan(), &b = packed::plan();
  const int32_t d = a.config.d_model;
  const tools::Clip clip = TestClip(21);
  Arena arena_a(a.arena_bytes), arena_b(b.arena_bytes);
  tools::StdThreadParallelFor pool(threads);
  Runtime ra, rb;
  ASSERT_TRUE(ra.Init(a, arena_a.data, a.arena_bytes).ok());
  ASSERT_TRUE(rb.Init(b, arena_b.data, b.arena_bytes).ok());
  rb.set_parallel_for(pool.get());
  std::vector<Feature> fa(static_cast<size_t>(d)), fb(fa.size());
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(ra.run_frame(Frame(clip, k), fa.data()).ok());
    ASSERT_TRUE(rb.run_frame(Frame(clip, k), fb.data()).ok());
    ASSERT_EQ(fa, fb) << "frame " << k;
    ASSERT_TRUE(ra.push_frame(Frame(clip, k)).ok());
    ASSERT_TRUE(rb.push_frame(Frame(clip, k)).ok());
  }
  Outputs oa(a), ob(b);
  ASSERT_TRUE(ra.infer(&oa.r).ok());
  ASSERT_TRUE(rb.infer(&ob.r).ok());
  EXPECT_EQ(oa.r.action, ob.r.action);
  ExpectBitIdentical(oa, ob);
}

void ExpectBitIdenticalToPortable(int frames, int threads) {
  if (portable::plan().tensors[portable::plan().frame_output].dtype == DType::kInt16)
    ExpectBitIdenticalToPortable<int16_t>(frames, threads);
  else
    ExpectBitIdenticalToPortable<int8_t>(frames, threads);
}

TEST(SQHOI_PACKED_SUITE, BitIdenticalToThePortablePackageOnEveryFrame) {
  if (!CpuRunsPacked()) GTEST_SKIP() << kNoVnni;
  ExpectBitIdenticalToPortable(portable::kFrames + 2, 3);
}

// The layout fixes the variant: with the scalar reference active, the
// portable package runs ref and the packed one still runs its packed convs
// and linears (the other ops ref); the bits agree.
TEST(SQHOI_PACKED_SUITE, PackedOpsRunTheirLayoutWhateverTheActiveVariant) {
  if (!CpuRunsPacked()) GTEST_SKIP() << kNoVnni;
  ASSERT_TRUE(kernels::SetKernelVariant(kernels::KernelVariant::kScalar).ok());
  ExpectBitIdenticalToPortable(SQHOI_SCALAR_FRAMES, 1);
  kernels::ResetKernelVariant();
}

TEST(SQHOI_PACKED_SUITE, MakesNoHeapCall) {
  if (!CpuRunsPacked()) GTEST_SKIP() << kNoVnni;
  const Plan& p = packed::plan();
  Arena arena(p.arena_bytes);
  const tools::Clip clip = TestClip(4);
  Outputs o(p);
  tools::StdThreadParallelFor pool(3);
  Runtime rt;
  int failures = 0;
  if (!rt.Init(p, arena.data, p.arena_bytes).ok()) ++failures;
  rt.set_parallel_for(pool.get());
  HeapCounter counter;
  for (int k = 0; k < 6; ++k) {
    if (!rt.push_frame(Frame(clip, k)).ok()) ++failures;
    if (k % 3 == 0 && !rt.infer(&o.r).ok()) ++failures;
  }
  const long calls = counter.calls();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(calls, 0);
}

// ValidatePlan on copies of the packed plan with one thing wrong.
struct PlanCopy {
  std::vector<TensorDesc> tensors;
  Plan plan;
  int16_t packed = kNoTensor;  // the first packed weights tensor
  PlanCopy() : tensors(packed::plan().tensors.data, packed::plan().tensors.data + packed::plan().tensors.size),
               plan(packed::plan()) {
    plan.tensors = {tensors.data(), static_cast<int32_t>(tensors.size())};
    for (int16_t i = 0; i < plan.tensors.size && packed == kNoTensor; ++i)
      if (tensors[i].layout != WeightLayout::kPlain) packed = i;
  }
};

TEST(SQHOI_PACKED_SUITE, ValidatePlanRejectsALayoutShapeOrBytesMismatch) {
  {
    PlanCopy c;
    c.tensors[c.packed].bytes -= 64;
    const Status s = ValidatePlan(c.plan);
    EXPECT_STREQ(s.message, "plan: packed weights bytes != PackedConv2dFilterBytes(layout, shape)");
    EXPECT_EQ(s.expected, c.tensors[c.packed].bytes + 64);
    EXPECT_EQ(s.found, c.packed);
  }
  {
    PlanCopy c;  // a shape whose packed size differs (one more output channel block)
    c.tensors[c.packed].shape.dims[0] += 16;
    EXPECT_STREQ(ValidatePlan(c.plan).message, "plan: packed weights bytes != PackedConv2dFilterBytes(layout, shape)");
  }
  {
    PlanCopy c;
    c.plan.target = Target::kPortable;
    EXPECT_STREQ(ValidatePlan(c.plan).message, "plan: packed weights in a layout the plan's target does not use");
  }
  {
    PlanCopy c;
    c.tensors[c.packed].offset += 4;
    EXPECT_STREQ(ValidatePlan(c.plan).message, "plan: packed weights not 64-byte aligned in the blob");
  }
  {
    PlanCopy c;  // 16x8 (int16-input) weights claimed packed: no such layout
    for (int16_t i = 0; i < c.plan.tensors.size; ++i) {
      const int16_t input = InputOfWeights(c.plan, i);
      const int64_t need = WeightLayoutBytes(WeightLayout::kVnni16x4, c.tensors[i].shape);
      if (input == kNoTensor || c.tensors[input].dtype != DType::kInt16 || need == 0 ||
          c.tensors[i].offset + need > c.plan.blob_bytes)
        continue;
      c.tensors[i].layout = WeightLayout::kVnni16x4;
      c.tensors[i].bytes = need;
      EXPECT_STREQ(ValidatePlan(c.plan).message, "plan: packed weights need an int8 input (16x8 ops have no packed layout)");
      break;
    }
  }
}

}  // namespace
}  // namespace sqhoi
