// Peer: oneDNN (Debian libdnnl-dev 2.6) running the 20 int8 convolutions of
// ResNet-18 at 256x256 back to back, with their real post-ops: ReLU after
// conv1 and each block's first conv, residual add (sum post-op, in place on
// the identity / downsample output) + ReLU after each block's second conv,
// none after the 1x1 downsample. NHWC u8 activations, s8 weights reordered
// once to oneDNN's preferred layout, s32 bias, per-channel output scales.
// Prints one JSON line: {"impl", "ms_median", "ms_min", "cpu_ms_median", "runs", ...}
// (wall ms and process CPU ms: with one thread CPU time ignores other load).
// The ISA is capped by the environment (ONEDNN_MAX_CPU_ISA); threads by
// OMP_NUM_THREADS. Built and run by tools/bench/peers.sh, not by CMake.
#include <dnnl.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

using dnnl::memory;
using tag = memory::format_tag;
using dt = memory::data_type;

struct Conv {
  dnnl::convolution_forward prim;
  memory weights, bias;
  memory* src;
  memory* dst;
  std::string impl;
};

struct Net {
  dnnl::engine eng{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{eng};
  std::vector<std::unique_ptr<memory>> buffers;
  std::vector<Conv> convs;
  std::mt19937 rng{1};

  memory* Buffer(int c, int hw) {
    memory::desc md({1, c, hw, hw}, dt::u8, tag::nhwc);
    buffers.push_back(std::make_unique<memory>(md, eng));
    auto* p = static_cast<uint8_t*>(buffers.back()->get_data_handle());
    for (size_t i = 0; i < md.get_size(); ++i) p[i] = static_cast<uint8_t>(rng() % 64);
    return buffers.back().get();
  }

  // src -> dst (created here unless given) with kernel k, stride s, pad p.
  memory* Add(memory* src, int cin, int hw, int cout, int k, int s, int p, bool sum, bool relu, memory* dst = nullptr) {
    const int ohw = (hw + 2 * p - k) / s + 1;
    if (dst == nullptr) dst = Buffer(cout, ohw);
    memory::desc wei_any({cout, cin, k, k}, dt::s8, tag::any);
    memory::desc bias_md({cout}, dt::s32, tag::x);
    dnnl::convolution_forward::desc d(dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct,
                                      src->get_desc(), wei_any, bias_md, dst->get_desc(), {s, s}, {p, p}, {p, p});
    dnnl::primitive_attr attr;
    std::vector<float> scales(static_cast<size_t>(cout));
    for (auto& v : scales) v = 1.0f / static_cast<float>(200 * k * cin) * static_cast<float>(1 + rng() % 4);
    attr.set_output_scales(2, scales);
    dnnl::post_ops po;
    if (sum) po.append_sum(1.0f);
    if (relu) po.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.0f, 0.0f);
    attr.set_post_ops(po);
    dnnl::convolution_forward::primitive_desc pd(d, attr, eng);

    memory user_w({{cout, cin, k, k}, dt::s8, tag::oihw}, eng);
    auto* w = static_cast<int8_t*>(user_w.get_data_handle());
    for (size_t i = 0; i < user_w.get_desc().get_size(); ++i) w[i] = static_cast<int8_t>(static_cast<int>(rng() % 255) - 127);
    Conv c{dnnl::convolution_forward(pd), memory(pd.weights_desc(), eng), memory(bias_md, eng), src, dst,
           pd.impl_info_str()};
    dnnl::reorder(user_w, c.weights).execute(stream, user_w, c.weights);
    auto* b = static_cast<int32_t*>(c.bias.get_data_handle());
    for (int i = 0; i < cout; ++i) b[i] = static_cast<int32_t>(rng() % 2000) - 1000;
    convs.push_back(std::move(c));
    return dst;
  }

  void Run() {
    for (Conv& c : convs)
      c.prim.execute(stream, {{DNNL_ARG_SRC, *c.src}, {DNNL_ARG_WEIGHTS, c.weights}, {DNNL_ARG_BIAS, c.bias},
                              {DNNL_ARG_DST, *c.dst}});
    stream.wait();
  }
};

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 30;
  if (runs < 1) {
    std::fprintf(stderr, "onednn_resnet18_convs: runs must be >= 1\n");
    return 2;
  }
  Net net;
  memory* image = net.Buffer(3, 256);
  net.Add(image, 3, 256, 64, 7, 2, 3, false, true);  // conv1 (the max pool is not a conv: layer1 gets its own input)
  memory* x = net.Buffer(64, 64);
  int cin = 64, hw = 64;
  for (int width : {64, 128, 256, 512}) {
    for (int block = 0; block < 2; ++block) {
      const int stride = (width != 64 && block == 0) ? 2 : 1;
      memory* residual = x;
      if (stride != 1 || cin != width) residual = net.Add(x, cin, hw, width, 1, stride, 0, false, false);
      memory* y = net.Add(x, cin, hw, width, 3, stride, 1, false, true);
      hw /= stride;
      net.Add(y, width, hw, width, 3, 1, 1, true, true, residual);  // residual add in place, then ReLU
      x = residual, cin = width;
    }
  }
  for (int i = 0; i < 3; ++i) net.Run();
  const auto cpu_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
  };
  std::vector<double> ms, cpu;
  for (int i = 0; i < runs; ++i) {
    const double c0 = cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    net.Run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(cpu_ms() - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  std::string impls;
  for (const Conv& c : net.convs)
    if (impls.find("\"" + c.impl + "\"") == std::string::npos) impls += (impls.empty() ? "\"" : ", \"") + c.impl + "\"";
  const char* cap = std::getenv("ONEDNN_MAX_CPU_ISA");
  std::printf("{\"peer\": \"onednn\", \"version\": \"%d.%d.%d\", \"max_cpu_isa\": \"%s\", \"convs\": %zu, "
              "\"impl\": [%s], \"runs\": %d, \"ms_median\": %.4f, \"ms_min\": %.4f, \"cpu_ms_median\": %.4f}\n",
              dnnl_version()->major, dnnl_version()->minor, dnnl_version()->patch, cap ? cap : "unrestricted",
              net.convs.size(), impls.c_str(), runs, ms[ms.size() / 2], ms.front(), cpu[cpu.size() / 2]);
  return 0;
}
