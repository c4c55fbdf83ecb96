#include "runtime/target.hpp"

#include "kernels/conv2d/conv2d.hpp"

namespace sqhoi {

kernels::KernelVariant LayoutVariant(WeightLayout layout) {
  switch (layout) {
    case WeightLayout::kPlain: return kernels::KernelVariant::kScalar;
    case WeightLayout::kVnni16x4: return kernels::KernelVariant::kAvx512Vnni;
    case WeightLayout::kNeonDot16x4: return kernels::KernelVariant::kNeonDot;
  }
  return kernels::KernelVariant::kScalar;
}

Shape WeightsAsFilter(const Shape& weights) {
  return weights.rank == 2 ? MakeShape(weights[0], 1, 1, weights[1]) : weights;
}

int64_t WeightLayoutBytes(WeightLayout layout, const Shape& weights) {
  if (layout == WeightLayout::kPlain) return weights.elements();
  if (layout != WeightLayout::kVnni16x4 && layout != WeightLayout::kNeonDot16x4) return 0;
  return kernels::PackedConv2dFilterBytes(LayoutVariant(layout), WeightsAsFilter(weights));
}

WeightLayout WeightLayoutFor(const TargetInfo& target, DType input, const Shape& weights) {
  if (input != DType::kInt8 || target.int8_input_layout == WeightLayout::kPlain) return WeightLayout::kPlain;
  return WeightLayoutBytes(target.int8_input_layout, weights) > 0 ? target.int8_input_layout : WeightLayout::kPlain;
}

}  // namespace sqhoi
