// The fixture and parameters of the per-variant kernel tests (test_variants,
// test_conv16x8): each test runs once per kernels::KernelVariant with that
// variant active, skipped with the reason where this build or CPU lacks it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "kernels/kernels.hpp"

namespace testing_util {

class KernelVariantTest : public ::testing::TestWithParam<sqhoi::kernels::KernelVariant> {
 protected:
  void SetUp() override {
    using namespace sqhoi::kernels;
    if (!KernelVariantSupported(GetParam()))
      GTEST_SKIP() << KernelVariantName(GetParam()) << " is not built into this binary or not supported by this CPU";
    ASSERT_TRUE(SetKernelVariant(GetParam()).ok());
    ASSERT_EQ(ActiveKernelVariant(), GetParam());
  }
  void TearDown() override { sqhoi::kernels::ResetKernelVariant(); }
};

inline auto AllKernelVariants() {
  using sqhoi::kernels::KernelVariant;
  return ::testing::Values(KernelVariant::kScalar, KernelVariant::kAvx2, KernelVariant::kAvx512Vnni,
                           KernelVariant::kNeonDot);
}

// A KernelContext whose scratch fits every test shape on any variant and up
// to 8 tasks (8 MiB, 64-byte aligned; the exact twins are tested apart).
inline sqhoi::kernels::KernelContext TestContext(const sqhoi::kernels::ParallelFor* parallel = nullptr) {
  alignas(64) static uint8_t scratch[8 << 20];
  return {scratch, sizeof(scratch), parallel};
}

// "neon-dot" -> "neondot": gtest parameter names are identifiers.
inline std::string KernelVariantParamName(const ::testing::TestParamInfo<sqhoi::kernels::KernelVariant>& info) {
  std::string name = sqhoi::kernels::KernelVariantName(info.param);
  name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
  return name;
}

}  // namespace testing_util
