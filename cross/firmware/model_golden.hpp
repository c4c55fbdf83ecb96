// Golden checksum of RunModelWorkload on the edge package (sqhoi_model_edge:
// tests/fixtures/edge checkpoint, default calibration), computed by the host
// build (tests/firmware, test_firmware_model). The host, aarch64 (qemu-user)
// and Cortex-M55 firmware builds must reproduce it bit for bit. It changes
// whenever codegen's quantization of the edge model changes: then update it
// from the value the host test prints.
#pragma once

#include <cstdint>

namespace sqhoi::firmware {

inline constexpr uint32_t kModelGoldenChecksum = 0x26b6e610u;

}  // namespace sqhoi::firmware
