// Cortex-M55 Helium (MVE) attention matmuls, bit-exact with ref::MatMulABt /
// MatMulAB, no scratch. A's offsets a - zp_a (int8, uint8 or int16 with zp 0)
// fit int16; B stays raw int8 and its zero point comes out once per row:
//   sum_k (a - zp_a)(b - zp_b) = sum_k (a - zp_a) b - zp_b * sum_k (a - zp_a).
// Each term and the result lie within the validated accumulator bound (|b| <=
// 128 <= MaxAbsOffset(zp_b)), so int32 sums are exact.
//   ABt (B [N][K]): one A row against 4 B rows, 8 depths per VMLADAVA.S16
//   (B widened by VLDRB.S16 as it loads); the depth tail is predicated.
//   AB (B [K][N]): 16 columns of C in 4 int32 vectors, VMLA by the scalar
//   a - zp_a per depth (B widened by VLDRB.S32); the column tail is predicated.
// Requantization and clamping 4 lanes at a time (fixedpoint_helium.hpp).
#include <arm_mve.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_helium.hpp"
#include "kernels/matmul/matmul_job.hpp"

namespace sqhoi::simd {
namespace {

// 8 elements of A from `p` as int16 offsets x - zp, zero in the lanes `pred` leaves off.
template <typename TA>
int16x8_t LoadOffsets(const TA* p, int32_t zp, mve_pred16_t pred) {
  int16x8_t x;
  if constexpr (sizeof(TA) == 2)
    x = vldrhq_z_s16(p, pred);
  else if constexpr (static_cast<TA>(-1) > 0)
    x = vreinterpretq_s16_u16(vldrbq_z_u16(p, pred));
  else
    x = vldrbq_z_s16(p, pred);
  return vsubq_m_n_s16(vdupq_n_s16(0), x, static_cast<int16_t>(zp), pred);
}

// Requantizes 4 sums, clamps, stores the first n lanes at c (int8 or int16).
void Store4(const MatMulJob& j, int32x4_t acc, void* c, int32_t n) {
  int32x4_t x = MultiplyByQuantizedMultiplier(acc, j.multiplier, j.shift);
  x = ClampAddZeroPoint(x, j.c_zero_point, j.min, j.max);
  const mve_pred16_t p = vctp32q(static_cast<uint32_t>(n));
  if (j.c_type == ElementType::kInt16)
    vstrhq_p_s32(static_cast<int16_t*>(c), x, p);
  else
    vstrbq_p_s32(static_cast<int8_t*>(c), x, p);
}

void* CAt(const MatMulJob& j, int32_t h, int32_t r, int32_t col) {
  const int64_t index = int64_t{h} * j.c_head + int64_t{r} * j.c_row + col;
  return j.c_type == ElementType::kInt16 ? static_cast<void*>(static_cast<int16_t*>(j.c) + index)
                                         : static_cast<void*>(static_cast<int8_t*>(j.c) + index);
}

template <typename TA>
void ABt(const MatMulJob& j) {
  for (int32_t h = 0; h < j.heads; ++h) {
    const TA* ah = static_cast<const TA*>(j.a) + int64_t{h} * j.a_head;
    const int8_t* bh = j.b + int64_t{h} * j.b_head;
    for (int32_t r = 0; r < j.m; ++r) {
      const TA* arow = ah + int64_t{r} * j.a_row;
      for (int32_t c0 = 0; c0 < j.n; c0 += 4) {
        const int32_t nc = j.n - c0 < 4 ? j.n - c0 : 4;
        const int8_t* b[4];
        for (int32_t i = 0; i < 4; ++i) b[i] = bh + int64_t{c0 + (i < nc ? i : nc - 1)} * j.b_row;  // repeats dropped
        int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0, sum_a = 0;
        for (int32_t k = 0; k < j.k; k += 8) {
          const mve_pred16_t p = vctp16q(static_cast<uint32_t>(j.k - k));
          const int16x8_t a = LoadOffsets(arow + k, j.a_zero_point, p);
          sum_a = vaddvaq_s16(sum_a, a);
          s0 = vmladavaq_s16(s0, a, vldrbq_z_s16(b[0] + k, p));
          s1 = vmladavaq_s16(s1, a, vldrbq_z_s16(b[1] + k, p));
          s2 = vmladavaq_s16(s2, a, vldrbq_z_s16(b[2] + k, p));
          s3 = vmladavaq_s16(s3, a, vldrbq_z_s16(b[3] + k, p));
        }
        const int32_t sums[4] = {s0, s1, s2, s3};
        const int32x4_t acc = vsubq_s32(vld1q_s32(sums), vdupq_n_s32(j.b_zero_point * sum_a));
        Store4(j, acc, CAt(j, h, r, c0), nc);
      }
    }
  }
}

template <typename TA>
void AB(const MatMulJob& j) {
  for (int32_t h = 0; h < j.heads; ++h) {
    const TA* ah = static_cast<const TA*>(j.a) + int64_t{h} * j.a_head;
    const int8_t* bh = j.b + int64_t{h} * j.b_head;
    for (int32_t r = 0; r < j.m; ++r) {
      const TA* arow = ah + int64_t{r} * j.a_row;
      int32_t sum_a = 0;
      for (int32_t k = 0; k < j.k; ++k) sum_a += arow[k] - j.a_zero_point;
      const int32x4_t correction = vdupq_n_s32(j.b_zero_point * sum_a);
      for (int32_t c0 = 0; c0 < j.n; c0 += 16) {
        const int32_t left = j.n - c0;
        const auto lanes = [left](int32_t from) {
          return vctp32q(static_cast<uint32_t>(left > from ? left - from : 0));
        };
        const mve_pred16_t p0 = lanes(0), p1 = lanes(4), p2 = lanes(8), p3 = lanes(12);
        int32x4_t acc0 = vdupq_n_s32(0), acc1 = acc0, acc2 = acc0, acc3 = acc0;
        const int8_t* b = bh + c0;
        for (int32_t k = 0; k < j.k; ++k, b += j.b_row) {
          const int32_t a = arow[k] - j.a_zero_point;
          acc0 = vmlaq_n_s32(acc0, vldrbq_z_s32(b, p0), a);
          acc1 = vmlaq_n_s32(acc1, vldrbq_z_s32(b + 4, p1), a);
          acc2 = vmlaq_n_s32(acc2, vldrbq_z_s32(b + 8, p2), a);
          acc3 = vmlaq_n_s32(acc3, vldrbq_z_s32(b + 12, p3), a);
        }
        const int32x4_t accs[4] = {acc0, acc1, acc2, acc3};
        for (int32_t i = 0; i < 4 && 4 * i < left; ++i)
          Store4(j, vsubq_s32(accs[i], correction), CAt(j, h, r, c0 + 4 * i), left - 4 * i < 4 ? left - 4 * i : 4);
      }
    }
  }
}

template <typename TA>
void Run(const MatMulJob& j) {
  if (j.b_transposed)
    ABt<TA>(j);
  else
    AB<TA>(j);
}

}  // namespace

void MatMulHelium(const MatMulJob& job) {
  switch (job.a_type) {
    case ElementType::kInt8: return Run<int8_t>(job);
    case ElementType::kUInt8: return Run<uint8_t>(job);
    case ElementType::kInt16: return Run<int16_t>(job);
    default: return;
  }
}

}  // namespace sqhoi::simd
