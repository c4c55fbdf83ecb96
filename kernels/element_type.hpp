// The element type behind a SIMD job's untyped pointers: jobs are plain data
// so that one variant function serves every typed entry point. Only <cstdint>
// and <type_traits>, as the job headers.
#pragma once

#include <cstdint>
#include <type_traits>

namespace sqhoi::simd {

enum class ElementType : int32_t { kInt8, kUInt8, kInt16, kInt32 };

template <typename T>
constexpr ElementType ElementTypeOf() {
  static_assert(std::is_same_v<T, int8_t> || std::is_same_v<T, uint8_t> || std::is_same_v<T, int16_t> ||
                    std::is_same_v<T, int32_t>,
                "an element type of the kernels: int8, uint8, int16 or int32");
  if constexpr (std::is_same_v<T, int8_t>) return ElementType::kInt8;
  if constexpr (std::is_same_v<T, uint8_t>) return ElementType::kUInt8;
  if constexpr (std::is_same_v<T, int16_t>) return ElementType::kInt16;
  return ElementType::kInt32;
}

}  // namespace sqhoi::simd
