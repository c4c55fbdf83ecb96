// AArch64 NEON attention matmuls (A * B^T and A * B), bit-exact with
// ref::MatMul*, in the scratch layout of MatMulScratch (matmul_job.hpp).
//   A * B^T with int8 A (Q * K^T): raw int8 rows, zero-padded to 16, meet in
//            sdot; the zero points come out afterwards:
//            sum (a - za)(b - zb) = sum ab - zb sum a - za sum b + K za zb
//            (sum ab, sum a, sum b are exact in int32 for K <= kMatMulMaxDepth,
//            and the result is the validated, int32-bounded sum itself);
//   A * B with uint8 A at zero point 0 (P * V, uint8 probabilities): udot
//            of A bytes and b' = b + 128 (u8), B packed as [K/4][N_pad][4]:
//            sum a (b - zb) = sum a b' - (128 + zb) sum a (sum a b' <= K * 255^2,
//            exact in int32 for K <= kMatMulMaxDepth);
//   other A types (int16 probabilities, int8 A * B, or a zero point): operands widened
//            to int16 offsets (a - za, b - zb; the dispatcher sends int16 A
//            only with za = 0) and multiplied with SMLAL into int32 (exact:
//            every partial sum is bounded by the validated accumulator bound);
//            A * B keeps B as [K][N_pad] int16 rows and broadcasts one A offset.
// Then TFLite requantization on 4 lanes, zero point, clamp, narrow store.
// Built with -march=armv8.2-a+dotprod; picked with kNeonDot.
#include <arm_neon.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_neon.hpp"
#include "kernels/matmul/matmul_job.hpp"

namespace sqhoi::simd {
namespace {

constexpr int32_t RoundUpTo(int32_t x, int32_t a) { return (x + a - 1) / a * a; }

// Row `r` of head `h` of A as int16 offsets a - zp, zero-padded to `padded`.
void LoadARow(const MatMulJob& j, int32_t h, int32_t r, int32_t padded, int16_t* dst) {
  const int64_t base = int64_t{h} * j.a_head + int64_t{r} * j.a_row;
  const int32_t zp = j.a_zero_point;
  switch (j.a_type) {
    case ElementType::kInt8: {
      const int8_t* a = static_cast<const int8_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kUInt8: {
      const uint8_t* a = static_cast<const uint8_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kInt16: {
      const int16_t* a = static_cast<const int16_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kInt32: break;  // not an A type (MatMulABt / MatMulAB take int8, uint8, int16)
  }
  for (int32_t t = j.k; t < padded; ++t) dst[t] = 0;
}

// Requantizes the n int32 sums of row r of head h and stores them.
void StoreRow(const MatMulJob& j, int32_t h, int32_t r, const int32_t* acc) {
  const int32x4_t mult = vdupq_n_s32(j.multiplier);
  const int32x4_t left = vdupq_n_s32(j.shift > 0 ? j.shift : 0), right_neg = vdupq_n_s32(j.shift > 0 ? 0 : j.shift);
  const int64_t base = int64_t{h} * j.c_head + int64_t{r} * j.c_row;
  for (int32_t c = 0; c < j.n; c += 4) {  // acc has whole vectors past n (MatMulScratch)
    int32x4_t x = MultiplyByQuantizedMultiplier(vld1q_s32(acc + c), mult, left, right_neg);
    x = ClampAddZeroPoint(x, j.c_zero_point, j.min, j.max);
    const int32_t n = j.n - c < 4 ? j.n - c : 4;
    if (j.c_type == ElementType::kInt16) {
      int16_t* out = static_cast<int16_t*>(j.c) + base + c;
      const int16x4_t y = vmovn_s32(x);  // clamped to int16 already
      if (n == 4) {
        vst1_s16(out, y);
      } else {
        int16_t lanes[4];
        vst1_s16(lanes, y);
        for (int32_t i = 0; i < n; ++i) out[i] = lanes[i];
      }
    } else {
      int8_t* out = static_cast<int8_t*>(j.c) + base + c;
      int16_t lanes[4];
      vst1_s16(lanes, vmovn_s32(x));  // clamped to int8 already
      for (int32_t i = 0; i < n; ++i) out[i] = static_cast<int8_t>(lanes[i]);
    }
  }
}

// Q * K^T: int8 A and B, sdot on raw bytes, zero points corrected per element.
void MatMulABtInt8Head(const MatMulJob& j, int32_t h, int8_t* b8, int8_t* a8, int32_t* bsum, int32_t* acc) {
  const int32_t kp = RoundUpTo(j.k, 16);
  for (int32_t col = 0; col < j.n; ++col) {  // B rows, zero-padded, and their sums
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{col} * j.b_row;
    int8_t* d = b8 + int64_t{col} * kp;
    int32_t s = 0;
    for (int32_t t = 0; t < j.k; ++t) d[t] = b[t], s += b[t];
    for (int32_t t = j.k; t < kp; ++t) d[t] = 0;
    bsum[col] = s;
  }
  const int64_t za = j.a_zero_point, zb = j.b_zero_point;
  for (int32_t r = 0; r < j.m; ++r) {
    const int8_t* a = static_cast<const int8_t*>(j.a) + int64_t{h} * j.a_head + int64_t{r} * j.a_row;
    int32_t asum = 0;
    for (int32_t t = 0; t < j.k; ++t) a8[t] = a[t], asum += a[t];
    for (int32_t t = j.k; t < kp; ++t) a8[t] = 0;
    for (int32_t c0 = 0; c0 < j.n; c0 += 4) {
      const int8_t* bc[4];
      for (int i = 0; i < 4; ++i) bc[i] = b8 + int64_t{c0 + i < j.n ? c0 + i : j.n - 1} * kp;
      int32x4_t s[4] = {vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s32(0)};
      for (int32_t t = 0; t < kp; t += 16) {
        const int8x16_t av = vld1q_s8(a8 + t);
        for (int i = 0; i < 4; ++i) s[i] = vdotq_s32(s[i], av, vld1q_s8(bc[i] + t));
      }
      int32_t four[4];
      vst1q_s32(four, vpaddq_s32(vpaddq_s32(s[0], s[1]), vpaddq_s32(s[2], s[3])));
      for (int i = 0; i < 4 && c0 + i < j.n; ++i)
        acc[c0 + i] = static_cast<int32_t>(four[i] - zb * asum - za * bsum[c0 + i] + int64_t{j.k} * za * zb);
    }
    StoreRow(j, h, r, acc);
  }
}

// A * B^T for uint8 / int16 A: int16 offsets, SMLAL, 4 columns per A chunk.
void MatMulABtWideHead(const MatMulJob& j, int32_t h, int16_t* b16, int16_t* a16, int32_t* acc) {
  const int32_t kp = RoundUpTo(j.k, 8);
  for (int32_t col = 0; col < j.n; ++col) {  // B rows as int16 offsets
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{col} * j.b_row;
    int16_t* d = b16 + int64_t{col} * kp;
    for (int32_t t = 0; t < j.k; ++t) d[t] = static_cast<int16_t>(b[t] - j.b_zero_point);
    for (int32_t t = j.k; t < kp; ++t) d[t] = 0;
  }
  for (int32_t r = 0; r < j.m; ++r) {
    LoadARow(j, h, r, kp, a16);
    for (int32_t c0 = 0; c0 < j.n; c0 += 4) {
      const int16_t* bc[4];
      for (int i = 0; i < 4; ++i) bc[i] = b16 + int64_t{c0 + i < j.n ? c0 + i : j.n - 1} * kp;
      int32x4_t s[4] = {vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s32(0)};
      for (int32_t t = 0; t < kp; t += 8) {
        const int16x8_t av = vld1q_s16(a16 + t);
        for (int i = 0; i < 4; ++i) {
          const int16x8_t bv = vld1q_s16(bc[i] + t);
          s[i] = vmlal_high_s16(vmlal_s16(s[i], vget_low_s16(av), vget_low_s16(bv)), av, bv);
        }
      }
      int32_t four[4];
      vst1q_s32(four, vpaddq_s32(vpaddq_s32(s[0], s[1]), vpaddq_s32(s[2], s[3])));
      for (int i = 0; i < 4 && c0 + i < j.n; ++i) acc[c0 + i] = four[i];
    }
    StoreRow(j, h, r, acc);
  }
}

// A * B: B as [K][N_pad] int16 offsets; each A offset (broadcast) meets up to
// 32 columns of its B row per step.
void MatMulABHead(const MatMulJob& j, int32_t h, int16_t* b16, int16_t* a16, int32_t* acc) {
  const int32_t np = RoundUpTo(j.n, 16);
  for (int32_t t = 0; t < j.k; ++t) {
    int16_t* d = b16 + int64_t{t} * np;
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{t} * j.b_row;
    for (int32_t col = 0; col < j.n; ++col) d[col] = static_cast<int16_t>(b[col] - j.b_zero_point);
    for (int32_t col = j.n; col < np; ++col) d[col] = 0;
  }
  for (int32_t r = 0; r < j.m; ++r) {
    LoadARow(j, h, r, j.k, a16);
    for (int32_t c0 = 0; c0 < np; c0 += 32) {  // up to 8 accumulators of 4 columns
      const int vecs = (np - c0) / 8 < 4 ? (np - c0) / 8 : 4;  // int16x8 column groups
      int32x4_t s[8];
      for (auto& v : s) v = vdupq_n_s32(0);
      for (int32_t t = 0; t < j.k; ++t) {
        const int16_t a = a16[t];
        const int16_t* brow = b16 + int64_t{t} * np + c0;
        for (int i = 0; i < vecs; ++i) {
          const int16x8_t bv = vld1q_s16(brow + 8 * i);
          s[2 * i] = vmlal_n_s16(s[2 * i], vget_low_s16(bv), a);
          s[2 * i + 1] = vmlal_high_n_s16(s[2 * i + 1], bv, a);
        }
      }
      for (int i = 0; i < 2 * vecs; ++i) vst1q_s32(acc + c0 + 4 * i, s[i]);
    }
    StoreRow(j, h, r, acc);
  }
}

// P * V for uint8 A with zero point 0: B as b' = b ^ 0x80 (u8) in
// [K_pad4/4][N_pad16][4]; each broadcast group of 4 A bytes meets 4 columns
// per udot, up to 64 columns per pass; A's row sum corrects b' back to b - zb.
void MatMulABUint8Head(const MatMulJob& j, int32_t h, uint8_t* b8, uint8_t* a8, int32_t* acc) {
  const int32_t np = RoundUpTo(j.n, 16), kp = RoundUpTo(j.k, 4);
  for (int32_t t = 0; t < kp; ++t) {
    uint8_t* d = b8 + int64_t{t / 4} * np * 4 + t % 4;
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{t} * j.b_row;
    for (int32_t col = 0; col < np; ++col)
      d[4 * col] = t < j.k && col < j.n ? static_cast<uint8_t>(b[col] ^ 0x80) : uint8_t{0};
  }
  const int32_t correction_factor = 128 + j.b_zero_point;
  for (int32_t r = 0; r < j.m; ++r) {
    const uint8_t* a = static_cast<const uint8_t*>(j.a) + int64_t{h} * j.a_head + int64_t{r} * j.a_row;
    int32_t asum = 0;
    for (int32_t t = 0; t < j.k; ++t) a8[t] = a[t], asum += a[t];
    for (int32_t t = j.k; t < kp; ++t) a8[t] = 0;  // padded depth: zero A, whatever b'
    const int32x4_t correction = vdupq_n_s32(correction_factor * asum);  // <= 255 * K * 255 < 2^31
    for (int32_t c0 = 0; c0 < np; c0 += 64) {
      const int vecs = (np - c0) / 4 < 16 ? (np - c0) / 4 : 16;  // 4-column accumulators
      uint32x4_t s[16];
      for (auto& v : s) v = vdupq_n_u32(0);
      for (int32_t t = 0; t < kp; t += 4) {
        uint32_t four;
        __builtin_memcpy(&four, a8 + t, 4);
        const uint8x16_t av = vreinterpretq_u8_u32(vdupq_n_u32(four));
        const uint8_t* brow = b8 + (int64_t{t / 4} * np + c0) * 4;
        for (int i = 0; i < vecs; ++i) s[i] = vdotq_u32(s[i], vld1q_u8(brow + 16 * i), av);
      }
      for (int i = 0; i < vecs; ++i)
        vst1q_s32(acc + c0 + 4 * i, vsubq_s32(vreinterpretq_s32_u32(s[i]), correction));
    }
    StoreRow(j, h, r, acc);
  }
}

}  // namespace

void MatMulNeon(const MatMulJob& j, uint8_t* scratch) {
  const MatMulScratchLayout layout = MatMulScratch(j.b_transposed, j.n, j.k);
  int16_t* b16 = reinterpret_cast<int16_t*>(scratch + layout.b16);
  int16_t* a16 = reinterpret_cast<int16_t*>(scratch + layout.a16);
  int32_t* acc = reinterpret_cast<int32_t*>(scratch + layout.acc);
  const bool int8_abt = j.b_transposed && j.a_type == ElementType::kInt8;
  for (int32_t h = 0; h < j.heads; ++h) {
    if (int8_abt) {
      // In b16's n * K_pad32 * 2 bytes: the int8 B rows [N][K_pad16], then
      // B's N column sums (4 N <= 32 N more bytes); the int8 A row in a16's.
      int8_t* b8 = reinterpret_cast<int8_t*>(b16);
      int32_t* bsum = reinterpret_cast<int32_t*>(b8 + int64_t{j.n} * RoundUpTo(j.k, 16));
      MatMulABtInt8Head(j, h, b8, reinterpret_cast<int8_t*>(a16), bsum, acc);
    } else if (!j.b_transposed && j.a_type == ElementType::kUInt8 && j.a_zero_point == 0) {
      // [K_pad4][N_pad16] bytes <= b16's K_pad2 * N_pad16 * 2; the A row in a16's bytes.
      MatMulABUint8Head(j, h, reinterpret_cast<uint8_t*>(b16), reinterpret_cast<uint8_t*>(a16), acc);
    } else if (j.b_transposed) {
      MatMulABtWideHead(j, h, b16, a16, acc);
    } else {
      MatMulABHead(j, h, b16, a16, acc);
    }
  }
}

}  // namespace sqhoi::simd
