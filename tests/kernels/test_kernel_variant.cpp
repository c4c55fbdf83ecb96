// KernelVariant selection (kernels/variant.hpp): the scalar variant and the
// detected best are always supported, a variant this build or CPU lacks is
// refused without changing the active one, and detection finds VNNI.
#include <gtest/gtest.h>

#include "kernels/kernels.hpp"

namespace sqhoi::kernels {
namespace {

TEST(KernelVariantSelection, ScalarIsAlwaysSupportedAndTheBestIsSupported) {
  EXPECT_TRUE(KernelVariantSupported(KernelVariant::kScalar));
  EXPECT_TRUE(KernelVariantSupported(BestKernelVariant()));
  ResetKernelVariant();
  EXPECT_EQ(ActiveKernelVariant(), BestKernelVariant());
  ASSERT_TRUE(SetKernelVariant(KernelVariant::kScalar).ok());
  EXPECT_EQ(ActiveKernelVariant(), KernelVariant::kScalar);
  ResetKernelVariant();
}

TEST(KernelVariantSelection, UnsupportedVariantIsRefusedAndNothingChanges) {
  ResetKernelVariant();
  const KernelVariant before = ActiveKernelVariant();
#if defined(__x86_64__)
  const KernelVariant foreign = KernelVariant::kNeonDot;
#else
  const KernelVariant foreign = KernelVariant::kAvx512Vnni;
#endif
  EXPECT_FALSE(KernelVariantSupported(foreign));
  const Status s = SetKernelVariant(foreign);
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  EXPECT_EQ(ActiveKernelVariant(), before);
}

#if defined(__x86_64__)
// This build machine has AVX-512 VNNI; on one that does not, the check is moot.
TEST(KernelVariantSelection, DetectionPicksVnniWhenTheCpuHasIt) {
  if (!__builtin_cpu_supports("avx512vnni") || !__builtin_cpu_supports("avx512bw"))
    GTEST_SKIP() << "CPU without AVX-512 VNNI";
  EXPECT_EQ(BestKernelVariant(), KernelVariant::kAvx512Vnni);
  EXPECT_TRUE(KernelVariantSupported(KernelVariant::kAvx2));
}
#endif

}  // namespace
}  // namespace sqhoi::kernels
