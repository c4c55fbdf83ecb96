// The edge backbone's 20 convolutions through sqhoi's Helium conv and
// CMSIS-NN's arm_convolve_wrapper_s8 on the Cortex-M55 (bare metal, qemu-system-arm
// mps3-an547), same shapes, same seeded int8 data and per-channel TFLite
// requantization. A marker call (sqhoi_armcount_mark) before and after each
// call lets the armcount plugin count each one exactly; the labels are
// printed at exit. Both compute TFLite's conv, so the outputs must be equal
// (checked). A benchmark peer only: built by tools/bench/m55_cmsis_nn.sh
// against a CMSIS-NN checkout, never by the project's build or CI.
#include <cstdint>
#include <cstring>

extern "C" {
#include "arm_nnfunctions.h"
}

#include "cross/board/board.h"
#include "kernels/kernels.hpp"

extern "C" __attribute__((noinline, noipa)) void sqhoi_armcount_mark() { __asm__ volatile("" ::: "memory"); }

namespace {

using namespace sqhoi;

struct ConvShape {
  const char* name;
  int32_t in_h, in_w, in_c, out_c, k, stride, pad;
};

// The edge package's backbone (models/configs edge: ResNet-18 at width 16, 96x96 input).
constexpr ConvShape kShapes[] = {
    {"conv1", 96, 96, 3, 16, 7, 2, 3},
    {"layer1.0.conv1", 24, 24, 16, 16, 3, 1, 1}, {"layer1.0.conv2", 24, 24, 16, 16, 3, 1, 1},
    {"layer1.1.conv1", 24, 24, 16, 16, 3, 1, 1}, {"layer1.1.conv2", 24, 24, 16, 16, 3, 1, 1},
    {"layer2.0.conv1", 24, 24, 16, 32, 3, 2, 1}, {"layer2.0.conv2", 12, 12, 32, 32, 3, 1, 1},
    {"layer2.0.downsample", 24, 24, 16, 32, 1, 2, 0},
    {"layer2.1.conv1", 12, 12, 32, 32, 3, 1, 1}, {"layer2.1.conv2", 12, 12, 32, 32, 3, 1, 1},
    {"layer3.0.conv1", 12, 12, 32, 64, 3, 2, 1}, {"layer3.0.conv2", 6, 6, 64, 64, 3, 1, 1},
    {"layer3.0.downsample", 12, 12, 32, 64, 1, 2, 0},
    {"layer3.1.conv1", 6, 6, 64, 64, 3, 1, 1}, {"layer3.1.conv2", 6, 6, 64, 64, 3, 1, 1},
    {"layer4.0.conv1", 6, 6, 64, 128, 3, 2, 1}, {"layer4.0.conv2", 3, 3, 128, 128, 3, 1, 1},
    {"layer4.0.downsample", 6, 6, 64, 128, 1, 2, 0},
    {"layer4.1.conv1", 3, 3, 128, 128, 3, 1, 1}, {"layer4.1.conv2", 3, 3, 128, 128, 3, 1, 1},
};

alignas(64) int8_t g_input[96 * 96 * 3];
alignas(64) int8_t g_filter[128 * 3 * 3 * 128];
int32_t g_bias[128], g_multiplier[128], g_shift[128];
Requantizer g_requant[128];
alignas(64) int8_t g_out_sqhoi[48 * 48 * 16];
alignas(64) int8_t g_out_cmsis[48 * 48 * 16];
alignas(64) uint8_t g_scratch[64 * 1024];

uint32_t g_state = 0x2545F491u;
int32_t Uniform(int32_t lo, int32_t hi) {
  g_state ^= g_state << 13, g_state ^= g_state >> 17, g_state ^= g_state << 5;
  return lo + static_cast<int32_t>(g_state % static_cast<uint32_t>(hi - lo + 1));
}

void WriteInt(int32_t v) {
  char text[12];
  int n = 11;
  text[n] = '\0';
  uint32_t u = v < 0 ? 0u - static_cast<uint32_t>(v) : static_cast<uint32_t>(v);
  do {
    text[--n] = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (v < 0) text[--n] = '-';
  sqhoi_board_write(text + n);
}

}  // namespace

int main() {
  if (kernels::BestKernelVariant() != kernels::KernelVariant::kHelium) {
    sqhoi_board_write("m55_cmsis_nn: this sqhoi build has no Helium kernels\n");
    return 2;
  }
  int differ = 0;
  for (const ConvShape& s : kShapes) {
    const int32_t out_h = (s.in_h + 2 * s.pad - s.k) / s.stride + 1, out_w = (s.in_w + 2 * s.pad - s.k) / s.stride + 1;
    const int32_t depth = s.k * s.k * s.in_c, in_n = s.in_h * s.in_w * s.in_c, out_n = out_h * out_w * s.out_c;
    for (int32_t i = 0; i < in_n; ++i) g_input[i] = static_cast<int8_t>(Uniform(-128, 127));
    for (int32_t i = 0; i < s.out_c * depth; ++i) g_filter[i] = static_cast<int8_t>(Uniform(-127, 127));
    const int32_t zp_in = -128, zp_out = static_cast<int8_t>(Uniform(-128, 0));
    for (int32_t c = 0; c < s.out_c; ++c) {
      g_bias[c] = Uniform(-20000, 20000);
      g_requant[c] = QuantizeMultiplier(static_cast<float>(Uniform(200, 2000)) * 1e-6f);
      g_multiplier[c] = g_requant[c].multiplier, g_shift[c] = g_requant[c].shift;
    }
    // sqhoi: the entry point the runtime calls (Helium), ReLU on the output.
    ref::Conv2dParams params;
    params.stride_h = params.stride_w = s.stride;
    params.padding = {s.pad, s.pad, s.pad, s.pad};
    params.activation = {zp_out, 127};
    const ref::Conv2dQuant quant{zp_in, zp_out, g_requant, nullptr};
    const Shape filter_shape = MakeShape(s.out_c, s.k, s.k, s.in_c);
    const kernels::KernelContext context{g_scratch, sizeof g_scratch, nullptr};
    if (kernels::Conv2dScratchBytes(filter_shape, kernels::ActivationType::kInt8, kernels::KernelVariant::kHelium) >
        static_cast<int64_t>(sizeof g_scratch))
      return 3;
    sqhoi_armcount_mark();
    const Status st = kernels::Conv2d(context, params, quant, {g_input, MakeShape(1, s.in_h, s.in_w, s.in_c)},
                                      {g_filter, filter_shape}, {g_bias, MakeShape(s.out_c)},
                                      static_cast<const ref::Conv2dResidual*>(nullptr),
                                      {g_out_sqhoi, MakeShape(1, out_h, out_w, s.out_c)});
    sqhoi_armcount_mark();
    // CMSIS-NN: the wrapper picks its kernel for the shape (1x1, 1xN or the im2col GEMM).
    cmsis_nn_conv_params cp{};
    cp.input_offset = -zp_in, cp.output_offset = zp_out;
    cp.stride = {s.stride, s.stride}, cp.padding = {s.pad, s.pad}, cp.dilation = {1, 1};
    cp.activation = {zp_out, 127};
    cmsis_nn_per_channel_quant_params qp{g_multiplier, g_shift};
    const cmsis_nn_dims in_d{1, s.in_h, s.in_w, s.in_c}, f_d{s.out_c, s.k, s.k, s.in_c}, b_d{1, 1, 1, s.out_c};
    const cmsis_nn_dims o_d{1, out_h, out_w, s.out_c};
    const int32_t buf = arm_convolve_wrapper_s8_get_buffer_size(&cp, &in_d, &f_d, &o_d);
    if (buf > static_cast<int32_t>(sizeof g_scratch)) return 4;
    cmsis_nn_context ctx{g_scratch, buf};
    sqhoi_armcount_mark();
    const arm_cmsis_nn_status cs =
        arm_convolve_wrapper_s8(&ctx, &cp, &qp, &in_d, g_input, &f_d, g_filter, &b_d, g_bias, &o_d, g_out_cmsis);
    sqhoi_armcount_mark();
    const bool same = std::memcmp(g_out_sqhoi, g_out_cmsis, static_cast<size_t>(out_n)) == 0;
    differ += same ? 0 : 1;
    sqhoi_board_write("conv\t");
    sqhoi_board_write(s.name);
    sqhoi_board_write("\t");
    WriteInt(out_h * out_w * s.out_c * depth);  // MACs
    sqhoi_board_write(st.ok() && cs == ARM_CMSIS_NN_SUCCESS ? (same ? "\tequal\n" : "\tDIFFER\n") : "\tERROR\n");
  }
  sqhoi_board_write(differ == 0 ? "m55_cmsis_nn: all outputs equal\n" : "m55_cmsis_nn: outputs differ\n");
  return differ == 0 ? 0 : 1;
}
