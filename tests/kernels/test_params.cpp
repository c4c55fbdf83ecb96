// Shared validation helpers of the reference kernels (kernels/params.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "kernels/params.hpp"

namespace sqhoi::ref {
namespace {

TEST(MaxAbsOffset, IsTheLargestDistanceFromTheZeroPoint) {
  static_assert(MaxAbsOffset<int8_t>(-128) == 255);
  static_assert(MaxAbsOffset<int8_t>(127) == 255);
  static_assert(MaxAbsOffset<int8_t>(0) == 128);
  static_assert(MaxAbsOffset<uint8_t>(0) == 255);
  static_assert(MaxAbsOffset<int16_t>(0) == 32768);
  for (int zp = -128; zp <= 127; ++zp) {
    int64_t worst = 0;
    for (int q = -128; q <= 127; ++q) worst = std::max<int64_t>(worst, std::abs(q - zp));
    ASSERT_EQ(MaxAbsOffset<int8_t>(zp), worst);
  }
}

TEST(CheckRequantizer, AcceptsExactlyTheShiftsMultiplyByQuantizedMultiplierSupports) {
  for (int shift = -40; shift <= 40; ++shift)
    EXPECT_EQ(CheckRequantizer({1 << 30, shift}, "r").ok(), shift >= -31 && shift <= 30) << shift;
  EXPECT_FALSE(CheckRequantizer({-1, 0}, "r").ok());
  EXPECT_TRUE(CheckRequantizer({0, 0}, "r").ok());
}

TEST(CheckSymmetricInt8Weights, NamesTheFirstMinus128) {
  std::vector<int8_t> w(100, 127);
  w[3] = -127;
  EXPECT_TRUE(CheckSymmetricInt8Weights(w.data(), 100, "conv1 weights").ok());
  w[42] = -128;
  w[77] = -128;
  const Status s = CheckSymmetricInt8Weights(w.data(), 100, "conv1 weights");
  EXPECT_STREQ(s.message, "conv1 weights");
  EXPECT_EQ(s.found, 42);
}

TEST(CheckActivation, RejectsEmptyAndOutOfTypeRanges) {
  EXPECT_TRUE(CheckActivation<int8_t>({-128, 127}, "a").ok());
  EXPECT_TRUE(CheckActivation<int8_t>({5, 5}, "a").ok());
  EXPECT_FALSE(CheckActivation<int8_t>({6, 5}, "a").ok());
  EXPECT_FALSE(CheckActivation<int8_t>({-129, 5}, "a").ok());
  EXPECT_TRUE(CheckActivation<int16_t>({-32768, 32767}, "a").ok());
  EXPECT_FALSE(CheckActivation<int8_t>({-32768, 32767}, "a").ok());
}

}  // namespace
}  // namespace sqhoi::ref
