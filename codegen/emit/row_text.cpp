#include "codegen/emit/row_text.hpp"

#include <cstdio>
#include <stdexcept>

#include "runtime/target.hpp"

namespace sqhoi::codegen {

std::string HexFloat(float v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}

std::string CppText(float v) { return HexFloat(v); }
std::string CppText(const Requantizer& r) {
  return "{.multiplier = " + CppText(r.multiplier) + ", .shift = " + CppText(r.shift) + "}";
}
std::string CppText(const QuantParams& q) {
  return "{.scale = " + HexFloat(q.scale) + ", .zero_point = " + CppText(q.zero_point) + "}";
}
std::string CppText(const Shape& s) { return "{.rank = " + CppText(s.rank) + ", .dims = " + CppText(s.dims) + "}"; }

const char* DTypeName(DType t) {
  switch (t) {
    case DType::kInt8: return "kInt8";
    case DType::kUInt8: return "kUInt8";
    case DType::kInt16: return "kInt16";
    case DType::kInt32: return "kInt32";
    case DType::kFloat32: return "kFloat32";
  }
  throw std::runtime_error("emit: dtype unknown");
}
std::string CppText(DType t) { return std::string("sqhoi::DType::") + DTypeName(t); }
std::string CppText(Region r) {
  switch (r) {
    case Region::kArena: return "sqhoi::Region::kArena";
    case Region::kBlob: return "sqhoi::Region::kBlob";
  }
  throw std::runtime_error("emit: region unknown");
}
std::string CppText(MaskKind k) {
  switch (k) {
    case MaskKind::kNone: return "sqhoi::MaskKind::kNone";
    case MaskKind::kKeyPadding: return "sqhoi::MaskKind::kKeyPadding";
    case MaskKind::kBlock: return "sqhoi::MaskKind::kBlock";
    case MaskKind::kSegmentPadding: return "sqhoi::MaskKind::kSegmentPadding";
  }
  throw std::runtime_error("emit: mask kind unknown");
}
std::string CppText(OpKind k) {
  const char* e = VisitOpKind(k, static_cast<const char*>(nullptr),
                              []<typename T>(KindTag<T>) { return OpTraits<T>::enumerator; });
  if (e == nullptr) throw std::runtime_error("emit: op kind unknown");
  return std::string("sqhoi::OpKind::") + e;
}

std::string CppText(WeightLayout layout) {
  if (layout != WeightLayout::kPlain && layout != WeightLayout::kVnni16x4 && layout != WeightLayout::kNeonDot16x4) throw std::runtime_error("emit: layout unknown");
  return std::string("sqhoi::WeightLayout::") + WeightLayoutEnumerator(layout);
}

}  // namespace sqhoi::codegen
