// The fixture and parameters of the per-variant kernel tests (the
// parameterized suites of tests/kernels/test_<op>.cpp): each test runs once
// per kernels::KernelVariant with that variant active, skipped with the
// reason where this build or CPU lacks it; and the aligned buffers they run in.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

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
                           KernelVariant::kNeonDot, KernelVariant::kHelium);
}

// Declares `fixture`, a KernelVariantTest whose TEST_Ps each run once per
// variant as AllVariants/fixture.Test/<variant> (gtest instantiates the whole
// suite, whether its TEST_Ps come before or after).
#define SQHOI_KERNEL_VARIANT_SUITE(fixture)                                                 \
  class fixture : public testing_util::KernelVariantTest {};                                \
  INSTANTIATE_TEST_SUITE_P(AllVariants, fixture, testing_util::AllKernelVariants(),         \
                           testing_util::KernelVariantParamName)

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

// Whether this CPU runs the AVX-512 VNNI packed layout (a packed filter read
// in place runs it whatever variant is active, or is refused).
inline bool CpuRunsVnni() {
  return sqhoi::kernels::KernelVariantSupported(sqhoi::kernels::KernelVariant::kAvx512Vnni);
}

// `bytes` of 64-byte aligned scratch (data aligned), for exact-size checks
// and packed filters.
struct Scratch {
  std::vector<uint8_t> storage;
  uint8_t* data = nullptr;
  explicit Scratch(int64_t bytes) : storage(static_cast<size_t>(bytes) + 64) {
    data = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
  }
};

// `filter` packed for `variant` (kernels::PackConv2dFilter, its `status`)
// into `size` aligned bytes it owns; `packed` points into them, so it is
// not copied.
struct PackedFilter {
  int64_t size;
  Scratch bytes;
  sqhoi::kernels::PackedConv2dFilter packed;
  sqhoi::Status status;
  PackedFilter(sqhoi::kernels::KernelVariant variant, sqhoi::TensorView<const int8_t> filter,
               sqhoi::TensorView<const int32_t> bias, int32_t input_zero_point)
      : size(sqhoi::kernels::PackedConv2dFilterBytes(variant, filter.shape)),
        bytes(size),
        status(sqhoi::kernels::PackConv2dFilter(variant, filter, bias, input_zero_point, bytes.data, size, &packed)) {}
  PackedFilter(const PackedFilter&) = delete;
  PackedFilter& operator=(const PackedFilter&) = delete;
};

}  // namespace testing_util
