// The attention op through the dispatch point: masks exclude keys exactly,
// fully masked queries output real 0, and the int8 result tracks float
// attention within a few output steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "kernels/softmax/softmax_params.hpp"
#include "runtime/op_runner.hpp"

namespace sqhoi {
namespace {

constexpr int kLq = 3, kLk = 6, kD = 8, kHeads = 2;
constexpr float kInScale = 1.0f / 16.0f, kScoreScale = 0.1f, kOutScale = 1.0f / 48.0f;

// Error budget: score rounding (half a 0.1 step = 0.05 in logits) moves
// probabilities by up to ~2.5% of |v| <= 2.5 in the worst direction (~0.03,
// the largest error seen), probabilities round to 1/256, output rounds by half
// a 1/48 step: 0.05 (2.4 output steps) bounds it with margin.
constexpr double kTolerance = 0.05;

struct AttentionCase {
  alignas(64) uint8_t arena[4096] = {};
  TensorDesc tensors[6];
  AttentionOp op;
  Plan plan;
  Op run{OpKind::kAttention, 0, 0, 5};  // tensor 5: the kernels' scratch (Op::scratch)

  explicit AttentionCase(MaskSpec mask) {
    const int64_t scratch = AttentionScratchBytes(kLq, kLk, DType::kInt8, DType::kUInt8);
    tensors[0] = {0, Region::kArena, DType::kInt8, 0, kLq * kD, MakeShape(kLq, kD), {kInScale, 3}};
    tensors[1] = {0, Region::kArena, DType::kInt8, 64, kLk * kD, MakeShape(kLk, kD), {kInScale, -5}};
    tensors[2] = {0, Region::kArena, DType::kInt8, 128, kLk * kD, MakeShape(kLk, kD), {kInScale, 2}};
    tensors[3] = {0, Region::kArena, DType::kInt8, 192, kLq * kD, MakeShape(kLq, kD), {kOutScale, -1}};
    tensors[4] = {0, Region::kArena, DType::kUInt8, 256, scratch, MakeShape(static_cast<int32_t>(scratch)), {}};
    op.q = 0, op.k = 1, op.v = 2, op.output = 3, op.scratch = 4;
    op.heads = kHeads;
    op.mask = mask;
    // 1/sqrt(d_head) folded into the score requantizer (q's scale in a real plan).
    const float acc_scale = kInScale * kInScale / std::sqrt(static_cast<float>(kD / kHeads));
    op.score_scale = QuantizeMultiplier(acc_scale / kScoreScale);
    ref::SoftmaxParams sp;
    EXPECT_TRUE(ref::MakeSoftmaxParams(kScoreScale, 1.0f, &sp).ok());
    op.softmax_logit_scale = sp.logit_scale;
    op.output_scale = QuantizeMultiplier(kInScale / 256.0f / kOutScale);
    plan.tensors = {tensors, 5};
    plan.attentions = {&op, 1};
    int64_t kernel_scratch = 64;
    for (int32_t v = 0; v < kernels::kKernelVariantCount; ++v)
      kernel_scratch = std::max(kernel_scratch, OpScratchBytes(plan, run, static_cast<kernels::KernelVariant>(v)));
    tensors[5] = {0, Region::kArena, DType::kUInt8, 320, kernel_scratch, MakeShape(static_cast<int32_t>(kernel_scratch)), {}};
    EXPECT_LE(320 + kernel_scratch, static_cast<int64_t>(sizeof(arena)));
    plan.tensors = {tensors, 6};
    plan.arena_bytes = sizeof(arena);
    std::mt19937 rng(7);
    for (int i = 0; i < 256; ++i) arena[i] = static_cast<uint8_t>(static_cast<int8_t>(rng() % 81) - 40);  // int8 in [-40, 40]: reals within +-2.5, scores within +-12.5
  }
  int8_t* Tensor(int i) { return reinterpret_cast<int8_t*>(arena + tensors[i].offset); }
  Status Run(int32_t valid) { return RunOp(plan, run, arena, valid); }
  float Real(int i, int row, int col) {
    return tensors[i].q.scale * static_cast<float>(Tensor(i)[row * kD + col] - tensors[i].q.zero_point);
  }
};

// Float attention with the same mask rule, for one query and output column.
double FloatAttention(AttentionCase& c, int32_t valid, int query, int col) {
  const int dh = kD / kHeads, h = col / dh;
  double scores[kLk], max_score = -1e30;
  bool any = false;
  for (int j = 0; j < kLk; ++j) {
    if (!KeyVisible(c.op.mask, valid, kLk, query, j)) continue;
    double s = 0;
    for (int e = h * dh; e < (h + 1) * dh; ++e) s += double{c.Real(0, query, e)} * c.Real(1, j, e);
    scores[j] = s / std::sqrt(double(dh));
    max_score = std::max(max_score, scores[j]);
    any = true;
  }
  if (!any) return 0.0;
  double sum = 0, out = 0;
  for (int j = 0; j < kLk; ++j)
    if (KeyVisible(c.op.mask, valid, kLk, query, j)) sum += std::exp(scores[j] - max_score);
  for (int j = 0; j < kLk; ++j)
    if (KeyVisible(c.op.mask, valid, kLk, query, j)) out += std::exp(scores[j] - max_score) / sum * c.Real(2, j, col);
  return out;
}

TEST(AttentionOp, MatchesFloatAttentionWithinAFewOutputSteps) {
  for (MaskSpec mask : {MaskSpec{MaskKind::kNone, 0, 1}, MaskSpec{MaskKind::kKeyPadding, 1, 1},
                        MaskSpec{MaskKind::kBlock, 0, 2}}) {
    AttentionCase c(mask);
    ASSERT_TRUE(c.Run(4).ok());
    for (int i = 0; i < kLq; ++i)
      for (int col = 0; col < kD; ++col)
        EXPECT_NEAR(c.Real(3, i, col), FloatAttention(c, 4, i, col), kTolerance)
            << "mask " << int(mask.kind) << " query " << i << " col " << col;
  }
}

TEST(AttentionOp, KeyPaddingIgnoresMaskedKeysExactly) {
  AttentionCase c({MaskKind::kKeyPadding, 1, 1});
  ASSERT_TRUE(c.Run(3).ok());  // keys 0..3 visible (token + 3 frames)
  int8_t before[kLq * kD];
  std::memcpy(before, c.Tensor(3), sizeof(before));
  for (int j = 4; j < kLk; ++j)
    for (int e = 0; e < kD; ++e) c.Tensor(1)[j * kD + e] = c.Tensor(2)[j * kD + e] = static_cast<int8_t>(100 - e * 20);
  ASSERT_TRUE(c.Run(3).ok());
  EXPECT_EQ(std::memcmp(before, c.Tensor(3), sizeof(before)), 0);
  c.Tensor(2)[3 * kD] = static_cast<int8_t>(c.Tensor(2)[3 * kD] + 60);  // a visible value changes the output
  ASSERT_TRUE(c.Run(3).ok());
  EXPECT_NE(std::memcmp(before, c.Tensor(3), sizeof(before)), 0);
}

TEST(AttentionOp, BlockMaskKeepsEachQueryInItsWindow) {
  AttentionCase c({MaskKind::kBlock, 0, 2});
  ASSERT_TRUE(c.Run(5).ok());  // query 0: keys 0,1; query 1: keys 2,3; query 2: key 4
  int8_t before[kLq * kD];
  std::memcpy(before, c.Tensor(3), sizeof(before));
  c.Tensor(2)[5 * kD + 1] = static_cast<int8_t>(c.Tensor(2)[5 * kD + 1] ^ 0x55);  // key 5 >= valid
  ASSERT_TRUE(c.Run(5).ok());
  EXPECT_EQ(std::memcmp(before, c.Tensor(3), sizeof(before)), 0);
  for (int e = 0; e < kD; ++e) c.Tensor(2)[4 * kD + e] = static_cast<int8_t>(-c.Tensor(2)[4 * kD + e]);
  ASSERT_TRUE(c.Run(5).ok());
  EXPECT_EQ(std::memcmp(before, c.Tensor(3), 2 * kD), 0) << "queries 0 and 1 must not see key 4";
  EXPECT_NE(std::memcmp(before + 2 * kD, c.Tensor(3) + 2 * kD, kD), 0) << "query 2 sees key 4";
}

TEST(AttentionOp, QueryWithNoVisibleKeyOutputsRealZero) {
  AttentionCase c({MaskKind::kBlock, 0, 2});
  ASSERT_TRUE(c.Run(2).ok());  // queries 1 and 2 have no present frame in their window
  for (int i = 1; i < kLq; ++i)
    for (int e = 0; e < kD; ++e) EXPECT_EQ(c.Tensor(3)[i * kD + e], c.tensors[3].q.zero_point) << i << "," << e;
  EXPECT_NEAR(c.Real(3, 0, 0), FloatAttention(c, 2, 0, 0), kTolerance);
}

TEST(AttentionOp, VisibleKeysReducesEveryMaskKind) {
  EXPECT_EQ(VisibleKeys({MaskKind::kNone, 0, 1}, 2, 9), 9);
  EXPECT_EQ(VisibleKeys({MaskKind::kKeyPadding, 1, 1}, 3, 9), 4);
  EXPECT_EQ(VisibleKeys({MaskKind::kKeyPadding, 1, 1}, 8, 9), 9);
  EXPECT_EQ(VisibleKeys({MaskKind::kBlock, 0, 4}, 5, 16), 5);
  EXPECT_EQ(VisibleKeys({MaskKind::kSegmentPadding, 1, 4}, 5, 5), 3);  // token + segments 0, 1
  EXPECT_TRUE(KeyVisible({MaskKind::kBlock, 0, 4}, 16, 16, 2, 9));
  EXPECT_FALSE(KeyVisible({MaskKind::kBlock, 0, 4}, 16, 16, 2, 12));
}

}  // namespace
}  // namespace sqhoi
