// C++ initializer text of plan values, for the emitted <name>_model.cpp: one
// printer per field type, and every row type with a schema
// (runtime/op_schema.hpp) printed field by field as designated initializers
// in declaration order. A field of a type without a printer does not compile,
// so no field can be left out. Deterministic: integers in decimal, floats as
// hex-float literals (bit-exact).
#pragma once

#include <concepts>
#include <cstddef>
#include <string>

#include "runtime/plan.hpp"

namespace sqhoi::codegen {

std::string HexFloat(float v);  // "0x1.8p-2f"

template <std::integral T>
std::string CppText(T v) {
  return std::to_string(static_cast<int64_t>(v));
}
std::string CppText(float v);
std::string CppText(const Requantizer& r);
std::string CppText(const QuantParams& q);
std::string CppText(const Shape& s);
std::string CppText(DType t);
std::string CppText(Region r);
std::string CppText(MaskKind k);
std::string CppText(OpKind k);
std::string CppText(WeightLayout layout);
template <typename T, size_t N>
std::string CppText(const T (&values)[N]);
template <SchemaRow T>
std::string CppText(const T& row);

template <typename T, size_t N>
std::string CppText(const T (&values)[N]) {
  std::string s = "{";
  for (size_t i = 0; i < N; ++i) s += (i ? ", " : "") + CppText(values[i]);
  return s + "}";
}

// "{.input = 3, .output = 4, ...}": every field of the row's schema.
template <SchemaRow T>
std::string CppText(const T& row) {
  std::string s = "{";
  bool first = true;
  ForEachField(row, [&](auto field, const auto& value) {
    s += (first ? "." : ", .") + std::string(field.name) + " = " + CppText(value);
    first = false;
  });
  return s + "}";
}

const char* DTypeName(DType t);  // "kInt8", ...

}  // namespace sqhoi::codegen
