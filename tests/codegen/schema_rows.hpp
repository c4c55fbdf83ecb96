// Rows of every schema type with every field moved away from its default,
// for the op schema tests (runtime/op_schema.hpp): each field gets its own
// value, so a printer or check that drops or swaps a field shows.
#pragma once

#include <concepts>
#include <cstddef>

#include "runtime/plan.hpp"

namespace sqhoi::testing {

// Moves `v` off its current value; `k` numbers the fields so that values differ.
template <std::integral T>
void Perturb(T& v, int& k) {
  v = static_cast<T>(v + 2 + k++);
}
inline void Perturb(float& v, int& k) { v += 0.375f + static_cast<float>(k++); }
inline void Perturb(Requantizer& r, int& k) {
  r.multiplier += 1 << 20 | k++;
  r.shift -= 1 + k++ % 5;
}
inline void Perturb(QuantParams& q, int& k) {
  Perturb(q.scale, k);
  Perturb(q.zero_point, k);
}
inline void Perturb(Shape& s, int& k) {
  s.rank = 3;
  for (int32_t& d : s.dims) Perturb(d, k);
}
inline void Perturb(DType& t, int&) { t = t == DType::kInt32 ? DType::kInt16 : DType::kInt32; }
inline void Perturb(Region& r, int&) { r = r == Region::kArena ? Region::kBlob : Region::kArena; }
inline void Perturb(MaskKind& m, int&) { m = m == MaskKind::kBlock ? MaskKind::kNone : MaskKind::kBlock; }
inline void Perturb(OpKind& o, int&) { o = o == OpKind::kLut ? OpKind::kConv : OpKind::kLut; }
inline void Perturb(WeightLayout& l, int&) {
  l = l == WeightLayout::kPlain ? WeightLayout::kVnni16x4 : WeightLayout::kPlain;
}
template <typename T, size_t N>
void Perturb(T (&values)[N], int& k);
template <SchemaRow T>
void Perturb(T& row, int& k);

template <typename T, size_t N>
void Perturb(T (&values)[N], int& k) {
  for (T& v : values) Perturb(v, k);
}
template <SchemaRow T>
void Perturb(T& row, int& k) {
  ForEachField(row, [&](auto, auto& value) { Perturb(value, k); });
}

template <SchemaRow T>
T Perturbed() {
  T row{};
  int k = 0;
  Perturb(row, k);
  return row;
}

// f(KindTag<T>{}) for every schema row type: the op kinds, then Op and TensorDesc.
template <typename F>
void ForEachRowType(F&& f) {
  ForEachOpKind(f);
  f(KindTag<Op>{});
  f(KindTag<TensorDesc>{});
}

}  // namespace sqhoi::testing
