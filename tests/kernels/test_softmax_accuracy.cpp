// Measures softmax output options on realistic attention rows (129 keys, the
// appearance encoder's T+1 tokens) and prints the table quoted in
// docs/numerics.md (Softmax and LayerNorm):
//   ./build/release/tests/kernels/test_softmax_accuracy
// Inputs: int32 Q*K^T accumulators (scale 1e-4 per unit) or the same logits
// requantized to int16 or int8 (symmetric per tensor, scale max|logit| / 32767
// or / 127).
// Outputs: int16 at 1/32768 or uint8 at 1/256. Error vs double softmax of the
// real logits: probabilities, and the attention output P*V for V ~ U(-1, 1).
// The assertions pin the conclusions the documentation draws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "kernels/softmax/softmax_ref.hpp"
#include "kernels/softmax/softmax_params.hpp"

namespace sqhoi::ref {
namespace {

constexpr int kKeys = 129, kRows = 400, kHeadDim = 64;

struct Errors {
  double max_p = 0;       // max |p_int - p| over all probabilities
  double mean_p = 0;      // mean |p_int - p|
  double max_mass = 0;    // max |sum p_int - 1| over rows
  double pv_rel_rms = 0;  // RMS(o_int - o) / RMS(o) of the attention output
};

struct Rows {
  std::vector<double> logits;  // [kRows][kKeys]
  std::vector<double> values;  // [kKeys][kHeadDim]
};

// sigma: std of the logits; peak: one key per row raised by this many logits.
Rows MakeRows(double sigma, double peak, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Rows r;
  r.logits.resize(kRows * kKeys);
  for (int i = 0; i < kRows; ++i)
    for (int k = 0; k < kKeys; ++k) r.logits[i * kKeys + k] = n(rng) + (k == i % kKeys ? peak : 0.0);
  r.values.resize(kKeys * kHeadDim);
  for (auto& v : r.values) v = u(rng);
  return r;
}

template <typename In, typename Out>
Errors Measure(const Rows& rows, float in_scale, int out_frac_bits) {
  std::vector<In> in(rows.logits.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const double q = std::round(rows.logits[i] / in_scale);
    in[i] = static_cast<In>(std::clamp(q, double{std::numeric_limits<In>::min()},
                                       double{std::numeric_limits<In>::max()}));
  }
  SoftmaxParams params;
  EXPECT_TRUE(MakeSoftmaxParams(in_scale, 1.0f, &params).ok());
  std::vector<Out> out(in.size());
  EXPECT_TRUE(Softmax(params, SoftmaxMask{}, {1, kRows, kKeys}, in.data(), out.data()).ok());
  Errors e;
  double pv_err2 = 0, pv_ref2 = 0;
  for (int r = 0; r < kRows; ++r) {
    const double* z = &rows.logits[r * kKeys];
    const double z_max = *std::max_element(z, z + kKeys);
    std::vector<double> p(kKeys);
    double sum = 0;
    for (int k = 0; k < kKeys; ++k) sum += p[k] = std::exp(z[k] - z_max);
    double mass = 0;
    for (int k = 0; k < kKeys; ++k) {
      p[k] /= sum;
      const double got = std::ldexp(static_cast<double>(out[r * kKeys + k]), -out_frac_bits);
      mass += got;
      e.max_p = std::max(e.max_p, std::abs(got - p[k]));
      e.mean_p += std::abs(got - p[k]);
    }
    e.max_mass = std::max(e.max_mass, std::abs(mass - 1.0));
    for (int c = 0; c < kHeadDim; ++c) {
      double o = 0, o_int = 0;
      for (int k = 0; k < kKeys; ++k) {
        o += p[k] * rows.values[k * kHeadDim + c];
        o_int += std::ldexp(static_cast<double>(out[r * kKeys + k]), -out_frac_bits) *
                 rows.values[k * kHeadDim + c];
      }
      pv_err2 += (o_int - o) * (o_int - o);
      pv_ref2 += o * o;
    }
  }
  e.mean_p /= kRows * kKeys;
  e.pv_rel_rms = std::sqrt(pv_err2 / pv_ref2);
  return e;
}

void Print(const char* what, const Errors& e) {
  std::printf("  %-14s max|dp| %.2e  mean|dp| %.2e  max|sum-1| %.2e  P*V rel RMS %.2e\n", what,
              e.max_p, e.mean_p, e.max_mass, e.pv_rel_rms);
}

TEST(SoftmaxAccuracy, Int16OutputFromInt32ScoresIsTheAccurateChoiceOn129Keys) {
  struct Case {
    double sigma, peak;
  };
  for (const Case c : {Case{0.5, 0}, Case{1, 0}, Case{2, 0}, Case{4, 0}, Case{1, 8}}) {
    const Rows rows = MakeRows(c.sigma, c.peak, 100 + static_cast<uint32_t>(c.sigma * 10 + c.peak));
    double max_abs = 0;
    for (double z : rows.logits) max_abs = std::max(max_abs, std::abs(z));
    const float s8 = static_cast<float>(max_abs / 127);
    std::printf("logits sigma %.1f peak %.0f (int8 scale %.3f):\n", c.sigma, c.peak, s8);
    const Errors i32_s16 = Measure<int32_t, int16_t>(rows, 1e-4f, 15);
    const Errors i32_u8 = Measure<int32_t, uint8_t>(rows, 1e-4f, 8);
    const float s16 = static_cast<float>(max_abs / 32767);
    const Errors i16_s16 = Measure<int16_t, int16_t>(rows, s16, 15);
    const Errors i8_s16 = Measure<int8_t, int16_t>(rows, s8, 15);
    const Errors i8_u8 = Measure<int8_t, uint8_t>(rows, s8, 8);
    Print("int32->int16", i32_s16);
    Print("int32->uint8", i32_u8);
    Print("int16->int16", i16_s16);
    Print("int8->int16", i8_s16);
    Print("int8->uint8", i8_u8);
    // Output rounding (0.55 LSB) plus the int32 input rounding: logits move by at
    // most 5e-5 each, which moves any p by at most 1e-4 * p <= 1e-4.
    EXPECT_LT(i32_s16.max_p, 0.55 / 32768 + 1e-4);
    EXPECT_LT(i32_u8.max_p, 0.55 / 256 + 1e-4);
    // int16 output is far more accurate than uint8 for the attention output.
    EXPECT_LT(i32_s16.pv_rel_rms * 20, i32_u8.pv_rel_rms);
    // int8 scores cost more than int32 scores at either output precision;
    // int16 scores (max|logit| / 32767) are within 2x of int32 and >= 4x better than int8.
    EXPECT_LT(i32_s16.pv_rel_rms, i8_s16.pv_rel_rms);
    EXPECT_LT(i16_s16.pv_rel_rms, 2 * i32_s16.pv_rel_rms);
    EXPECT_LT(i16_s16.pv_rel_rms * 4, i8_s16.pv_rel_rms);
  }
}

}  // namespace
}  // namespace sqhoi::ref
