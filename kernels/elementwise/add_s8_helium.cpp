// Cortex-M55 Helium (MVE) TFLite ADD, bit-exact with ref::Add<int8_t> and
// ref::AddMixed: 4 int32 lanes per step (VLDRB.S32 / VLDRH.S32 widen as they
// load), the conv epilogue's ResidualAddLanes, predicated narrowing stores for
// the tail. In place is fine: each element is read before it is written.
#include <arm_mve.h>

#include "kernels/conv2d/conv2d_helium.hpp"
#include "kernels/elementwise/add_job.hpp"

namespace sqhoi::simd {

void AddHelium(const AddJob& j) {
  for (int64_t i = 0; i < j.count; i += 4) {
    const mve_pred16_t p = vctp32q(static_cast<uint32_t>(j.count - i < 4 ? j.count - i : 4));
    const int32x4_t x = ResidualAddLanes(j.add, vldrbq_z_s32(j.input1 + i, p), vldrbq_z_s32(j.add.input + i, p));
    vstrbq_p_s32(j.output + i, x, p);
  }
}

void AddMixedHelium(const AddMixedJob& j) {
  for (int64_t i = 0; i < j.count; i += 4) {
    const mve_pred16_t p = vctp32q(static_cast<uint32_t>(j.count - i < 4 ? j.count - i : 4));
    const int32x4_t a =
        j.input1_int16 != nullptr ? vldrhq_z_s32(j.input1_int16 + i, p) : vldrbq_z_s32(j.input1_int8 + i, p);
    vstrhq_p_s32(j.output + i, ResidualAddLanes(j.add, a, vldrbq_z_s32(j.add.input + i, p)), p);
  }
}

}  // namespace sqhoi::simd
