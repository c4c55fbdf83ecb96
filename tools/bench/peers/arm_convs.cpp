// The ARM conv peer (tools/bench/arm_peers.sh): int8 convolutions through
// XNNPACK (Debian libxnnpack-dev:arm64, qs8 per-channel "qc8" NHWC operators)
// or through sqhoi's conv kernels, one implementation per run, under qemu-aarch64
// with the armcount plugin. A call to sqhoi_armcount_mark() precedes every
// counted conv and follows the last; the k-th label line written to --labels
// names the conv of segment k. Each conv runs once uncounted first (XNNPACK's
// operator creation and setup, sqhoi's filter packing and that warm-up run are
// outside the marks), then `count` times counted. Built by arm_peers.sh with the
// aarch64 cross compiler, not by CMake; not part of CI.
//
//   arm_convs --impl xnnpack|sqhoi --shapes FILE --labels FILE
// FILE: one conv per line, "name in_h in_w cin cout kh kw stride pad_top pad_left count".
#include <xnnpack.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"

extern "C" __attribute__((noinline, noipa)) void sqhoi_armcount_mark() { __asm__ volatile("" ::: "memory"); }

namespace {

struct Shape {
  std::string name;
  int in_h, in_w, cin, cout, kh, kw, stride, pad_top, pad_left, count;
  int OutH() const { return (in_h + 2 * pad_top - kh) / stride + 1; }
  int OutW() const { return (in_w + 2 * pad_left - kw) / stride + 1; }
};

[[noreturn]] void Fail(const std::string& m) {
  std::fprintf(stderr, "arm_convs: %s\n", m.c_str());
  std::exit(1);
}

struct Data {
  std::vector<int8_t> input, filter, output;
  std::vector<int32_t> bias;
  std::vector<float> kernel_scale;
  std::vector<sqhoi::Requantizer> requant;
  explicit Data(const Shape& s) {
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> byte(-128, 127), weight(-127, 127), b(-20000, 20000);
    input.resize(size_t(s.in_h) * s.in_w * s.cin);
    for (auto& v : input) v = static_cast<int8_t>(byte(rng));
    filter.resize(size_t(s.cout) * s.kh * s.kw * s.cin);
    for (auto& v : filter) v = static_cast<int8_t>(weight(rng));
    output.resize(size_t(s.OutH()) * s.OutW() * s.cout);
    for (int c = 0; c < s.cout; ++c) {
      bias.push_back(b(rng));
      // One per-channel scale for both: s_in * s_w[c] / s_out with s_in = 1, s_out = 1.
      kernel_scale.push_back(1.0f / float(300 * s.kh * s.cin) * (1.0f + 0.01f * float(c % 7)));
      requant.push_back(sqhoi::QuantizeMultiplier(kernel_scale.back()));
    }
  }
};

constexpr int kInputZeroPoint = -7, kOutputZeroPoint = -3, kOutMin = -3, kOutMax = 127;  // fused ReLU

class XnnConv {
 public:
  XnnConv(const Shape& s, Data& d) {
    if (xnn_create_convolution2d_nhwc_qc8(s.pad_top, s.pad_left, s.pad_top, s.pad_left, s.kh, s.kw, s.stride, s.stride,
                                          1, 1, 1, s.cin, s.cout, s.cin, s.cout, kInputZeroPoint, 1.0f,
                                          d.kernel_scale.data(), d.filter.data(), d.bias.data(), kOutputZeroPoint, 1.0f,
                                          kOutMin, kOutMax, 0, &op_) != xnn_status_success)
      Fail("xnn_create_convolution2d_nhwc_qc8 failed for " + s.name);
    if (xnn_setup_convolution2d_nhwc_qc8(op_, 1, s.in_h, s.in_w, d.input.data(), d.output.data(), nullptr) !=
        xnn_status_success)
      Fail("xnn_setup_convolution2d_nhwc_qc8 failed for " + s.name);
  }
  void Run() {
    if (xnn_run_operator(op_, nullptr) != xnn_status_success) Fail("xnn_run_operator failed");
  }

 private:
  xnn_operator_t op_ = nullptr;
};

class SqhoiConv {
 public:
  SqhoiConv(const Shape& s, Data& d) : s_(s), d_(d) {
    using namespace sqhoi::kernels;
    const KernelVariant v = ActiveKernelVariant();
    const sqhoi::Shape fshape = sqhoi::MakeShape(s.cout, s.kh, s.kw, s.cin);
    const int64_t packed_bytes = PackedConv2dFilterBytes(v, fshape);
    if (packed_bytes > 0) {  // the variant has a packed layout: what codegen ships for it
      packed_storage_.resize(size_t(packed_bytes) + 64);
      uint8_t* aligned =
          packed_storage_.data() + (64 - reinterpret_cast<uintptr_t>(packed_storage_.data()) % 64) % 64;
      if (!PackConv2dFilter(v, {d.filter.data(), fshape}, {d.bias.data(), sqhoi::MakeShape(s.cout)}, kInputZeroPoint,
                            aligned, packed_bytes, &packed_)
               .ok())
        Fail("PackConv2dFilter failed for " + s.name);
      scratch_.resize(size_t(Conv2dPackedScratchBytes(fshape, sqhoi::MakeShape(1, s.OutH(), s.OutW(), s.cout),
                                                      ActivationType::kInt8, v)) + 64);
    } else {
      scratch_.resize(size_t(Conv2dScratchBytes(fshape, ActivationType::kInt8, v)) + 64);
    }
    use_packed_ = packed_bytes > 0;
  }
  void Run() {
    using namespace sqhoi::kernels;
    uint8_t* scratch = scratch_.data() + (64 - reinterpret_cast<uintptr_t>(scratch_.data()) % 64) % 64;
    const KernelContext ctx{scratch, static_cast<int64_t>(scratch_.size() - 64), nullptr};
    const sqhoi::ref::Conv2dParams params{s_.stride, s_.stride, {s_.pad_top, s_.pad_left, s_.pad_top, s_.pad_left},
                                          {kOutMin, kOutMax}};
    const sqhoi::ref::Conv2dQuant quant{kInputZeroPoint, kOutputZeroPoint, d_.requant.data(), nullptr};
    const sqhoi::TensorView<const int8_t> in{d_.input.data(), sqhoi::MakeShape(1, s_.in_h, s_.in_w, s_.cin)};
    const sqhoi::TensorView<int8_t> out{d_.output.data(), sqhoi::MakeShape(1, s_.OutH(), s_.OutW(), s_.cout)};
    const sqhoi::Status st =
        use_packed_ ? Conv2dPacked(ctx, params, quant, in, packed_, nullptr, out)
                    : Conv2d(ctx, params, quant, in, {d_.filter.data(), sqhoi::MakeShape(s_.cout, s_.kh, s_.kw, s_.cin)},
                             {d_.bias.data(), sqhoi::MakeShape(s_.cout)}, nullptr, out);
    if (!st.ok()) Fail("sqhoi Conv2d failed for " + s_.name);
  }

 private:
  const Shape& s_;
  Data& d_;
  std::vector<uint8_t> packed_storage_, scratch_;
  sqhoi::kernels::PackedConv2dFilter packed_;
  bool use_packed_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  std::string impl, shapes_path, labels_path;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--impl") impl = argv[i + 1];
    else if (a == "--shapes") shapes_path = argv[i + 1];
    else if (a == "--labels") labels_path = argv[i + 1];
    else Fail("unknown option " + a);
  }
  if ((impl != "xnnpack" && impl != "sqhoi") || shapes_path.empty() || labels_path.empty())
    Fail("usage: arm_convs --impl xnnpack|sqhoi --shapes FILE --labels FILE");
  std::vector<Shape> shapes;
  FILE* f = std::fopen(shapes_path.c_str(), "r");
  if (f == nullptr) Fail("cannot read " + shapes_path);
  char name[256];
  Shape s;
  while (std::fscanf(f, "%255s %d %d %d %d %d %d %d %d %d %d", name, &s.in_h, &s.in_w, &s.cin, &s.cout, &s.kh, &s.kw,
                     &s.stride, &s.pad_top, &s.pad_left, &s.count) == 11) {
    s.name = name;
    shapes.push_back(s);
  }
  std::fclose(f);
  if (shapes.empty()) Fail("no shapes in " + shapes_path);
  if (impl == "xnnpack" && xnn_initialize(nullptr) != xnn_status_success) Fail("xnn_initialize failed");

  std::vector<std::string> labels;
  for (const Shape& sh : shapes) {
    Data d(sh);
    auto count = [&](auto& conv) {
      conv.Run();  // uncounted warm-up (first-call work)
      for (int r = 0; r < sh.count; ++r) {
        labels.push_back(sh.name);
        sqhoi_armcount_mark();
        conv.Run();
      }
    };
    if (impl == "xnnpack") {
      XnnConv conv(sh, d);
      count(conv);
    } else {
      SqhoiConv conv(sh, d);
      count(conv);
    }
    labels.push_back("-");  // between convs: data set-up, not counted
    sqhoi_armcount_mark();
  }
  FILE* out = std::fopen(labels_path.c_str(), "w");
  if (out == nullptr) Fail("cannot write " + labels_path);
  std::fprintf(out, "impl\t%s\nvariant\t%s\n", impl.c_str(),
               impl == "sqhoi" ? sqhoi::kernels::KernelVariantName(sqhoi::kernels::ActiveKernelVariant()) : "xnnpack");
  for (const std::string& l : labels) std::fprintf(out, "mark\t%s\n", l.c_str());
  return std::fclose(out) == 0 ? 0 : 1;
}
