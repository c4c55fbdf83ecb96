// sqhoi-kernels-bench: the 20 ResNet-18 convolutions of the paper config
// (256x256 input) per kernel variant, in GMAC/s, plus an AVX-512 VNNI peak
// microkernel (independent vpdpbusd accumulators, no dependency chain) so
// each conv also reports its fraction of that peak ("of_vnni_peak").
//
//   sqhoi-kernels-bench --benchmark_filter=avx512vnni --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "tools/bench/sqhoi_bench/peak.hpp"


namespace {

using sqhoi::kernels::KernelVariant;

struct ConvShape {
  const char* name;
  int32_t in_hw, cin, cout, k, stride, pad, count;  // count: how often it occurs in ResNet-18
  int32_t OutHw() const { return (in_hw + 2 * pad - k) / stride + 1; }
  int64_t Macs() const { return int64_t{OutHw()} * OutHw() * cout * k * k * cin; }
};

// ResNet-18 at 256x256: stem, then per stage the 3x3 convs and the 1x1/2 downsample.
const ConvShape kShapes[] = {
    {"conv1_7x7s2", 256, 3, 64, 7, 2, 3, 1},     {"layer1_3x3", 64, 64, 64, 3, 1, 1, 4},
    {"layer2_3x3s2", 64, 64, 128, 3, 2, 1, 1},   {"layer2_3x3", 32, 128, 128, 3, 1, 1, 3},
    {"layer2_1x1s2", 64, 64, 128, 1, 2, 0, 1},   {"layer3_3x3s2", 32, 128, 256, 3, 2, 1, 1},
    {"layer3_3x3", 16, 256, 256, 3, 1, 1, 3},    {"layer3_1x1s2", 32, 128, 256, 1, 2, 0, 1},
    {"layer4_3x3s2", 16, 256, 512, 3, 2, 1, 1},  {"layer4_3x3", 8, 512, 512, 3, 1, 1, 3},
    {"layer4_1x1s2", 16, 256, 512, 1, 2, 0, 1},
};

double g_vnni_peak_macs_per_s = 0;  // measured in main, 0 if no VNNI

struct ConvData {
  std::vector<int8_t> input, filter, output, pad_values;
  std::vector<int32_t> bias;
  std::vector<sqhoi::Requantizer> requant;
  explicit ConvData(const ConvShape& s) {
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> byte(-128, 127), weight(-127, 127), b(-20000, 20000);
    input.resize(size_t(s.in_hw) * s.in_hw * s.cin);
    for (auto& v : input) v = static_cast<int8_t>(byte(rng));
    filter.resize(size_t(s.cout) * s.k * s.k * s.cin);
    for (auto& v : filter) v = static_cast<int8_t>(weight(rng));
    output.resize(size_t(s.OutHw()) * s.OutHw() * s.cout);
    pad_values.assign(size_t(s.cin), 5);
    for (int c = 0; c < s.cout; ++c) {
      bias.push_back(b(rng));
      requant.push_back(sqhoi::QuantizeMultiplier(1.0f / float(300 * s.k * s.cin)));
    }
  }
};

// Kernel scratch for every shape here (a few hundred KiB at most), 64-byte aligned.
sqhoi::kernels::KernelContext BenchContext() {
  alignas(64) static uint8_t scratch[1 << 20];
  return {scratch, sizeof(scratch), nullptr};
}

sqhoi::Status RunConv(const ConvShape& s, ConvData& d) {
  const sqhoi::ref::Conv2dParams params{s.stride, s.stride, {s.pad, s.pad, s.pad, s.pad}, {-3, 127}};  // fused ReLU
  const sqhoi::ref::Conv2dQuant quant{-7, -3, d.requant.data(), s.cin == 3 ? d.pad_values.data() : nullptr};
  return sqhoi::kernels::Conv2d(BenchContext(), params, quant, {d.input.data(), sqhoi::MakeShape(1, s.in_hw, s.in_hw, s.cin)},
                                {d.filter.data(), sqhoi::MakeShape(s.cout, s.k, s.k, s.cin)},
                                {d.bias.data(), sqhoi::MakeShape(s.cout)}, nullptr,
                                {d.output.data(), sqhoi::MakeShape(1, s.OutHw(), s.OutHw(), s.cout)});
}

// The filter packed for `v` (PackConv2dFilter), in a 64-byte aligned buffer.
struct PackedData {
  std::vector<uint8_t> storage;
  sqhoi::kernels::PackedConv2dFilter packed;
  bool ok = false;
  PackedData(const ConvShape& s, const ConvData& d, KernelVariant v) {
    const sqhoi::Shape shape = sqhoi::MakeShape(s.cout, s.k, s.k, s.cin);
    const int64_t bytes = sqhoi::kernels::PackedConv2dFilterBytes(v, shape);
    storage.resize(size_t(bytes) + 64);
    uint8_t* aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
    ok = sqhoi::kernels::PackConv2dFilter(v, {d.filter.data(), shape}, {d.bias.data(), sqhoi::MakeShape(s.cout)}, -7,
                                          aligned, bytes, &packed)
             .ok();
  }
};

sqhoi::Status RunConvPacked(const ConvShape& s, ConvData& d, const PackedData& p) {
  const sqhoi::ref::Conv2dParams params{s.stride, s.stride, {s.pad, s.pad, s.pad, s.pad}, {-3, 127}};
  const sqhoi::ref::Conv2dQuant quant{-7, -3, d.requant.data(), s.cin == 3 ? d.pad_values.data() : nullptr};
  return sqhoi::kernels::Conv2dPacked(BenchContext(), params, quant, {d.input.data(), sqhoi::MakeShape(1, s.in_hw, s.in_hw, s.cin)},
                                      p.packed, nullptr,
                                      {d.output.data(), sqhoi::MakeShape(1, s.OutHw(), s.OutHw(), s.cout)});
}

void SetRates(benchmark::State& state, int64_t macs) {
  state.counters["GMAC/s"] = benchmark::Counter(double(macs) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  if (g_vnni_peak_macs_per_s > 0)
    state.counters["of_vnni_peak"] =
        benchmark::Counter(double(macs) / g_vnni_peak_macs_per_s, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Conv(benchmark::State& state, KernelVariant v, ConvShape s) {
  if (!sqhoi::kernels::SetKernelVariant(v).ok()) return state.SkipWithError("variant not supported here");
  ConvData d(s);
  for (auto _ : state) {
    if (!RunConv(s, d).ok()) return state.SkipWithError("conv2d failed");
    benchmark::DoNotOptimize(d.output.data());
    benchmark::ClobberMemory();
  }
  SetRates(state, s.Macs());
}

// All 20 convs of one frame back to back (each shape `count` times).
void BM_ResNet18Convs(benchmark::State& state, KernelVariant v) {
  if (!sqhoi::kernels::SetKernelVariant(v).ok()) return state.SkipWithError("variant not supported here");
  std::vector<ConvData> data;
  int64_t macs = 0;
  for (const ConvShape& s : kShapes) data.emplace_back(s), macs += s.Macs() * s.count;
  for (auto _ : state) {
    for (size_t i = 0; i < data.size(); ++i)
      for (int r = 0; r < kShapes[i].count; ++r)
        if (!RunConv(kShapes[i], data[i]).ok()) return state.SkipWithError("conv2d failed");
    benchmark::ClobberMemory();
  }
  SetRates(state, macs);
}

// Conv2dPacked on filters packed ahead of time (packing not timed).
void BM_ConvPacked(benchmark::State& state, KernelVariant v, ConvShape s) {
  if (!sqhoi::kernels::SetKernelVariant(v).ok()) return state.SkipWithError("variant not supported here");
  ConvData d(s);
  const PackedData p(s, d, v);
  if (!p.ok) return state.SkipWithError("PackConv2dFilter failed");
  for (auto _ : state) {
    if (!RunConvPacked(s, d, p).ok()) return state.SkipWithError("conv2d packed failed");
    benchmark::DoNotOptimize(d.output.data());
    benchmark::ClobberMemory();
  }
  SetRates(state, s.Macs());
}

void BM_ResNet18ConvsPacked(benchmark::State& state, KernelVariant v) {
  if (!sqhoi::kernels::SetKernelVariant(v).ok()) return state.SkipWithError("variant not supported here");
  std::vector<ConvData> data;
  std::vector<PackedData> packed;
  int64_t macs = 0;
  for (const ConvShape& s : kShapes) data.emplace_back(s), macs += s.Macs() * s.count;
  for (size_t i = 0; i < data.size(); ++i) packed.emplace_back(kShapes[i], data[i], v);
  for (auto _ : state) {
    for (size_t i = 0; i < data.size(); ++i)
      for (int r = 0; r < kShapes[i].count; ++r)
        if (!RunConvPacked(kShapes[i], data[i], packed[i]).ok()) return state.SkipWithError("conv2d packed failed");
    benchmark::ClobberMemory();
  }
  SetRates(state, macs);
}

// The register-resident VNNI loop of sqhoi-bench (tools/bench/sqhoi_bench/peak.cpp).
void BM_VnniPeak(benchmark::State& state) {
  if (!sqhoi::kernels::KernelVariantSupported(KernelVariant::kAvx512Vnni))
    return state.SkipWithError("no AVX-512 VNNI");
  const int64_t iters = 1 << 16;
  int64_t macs = 0;
  for (auto _ : state) benchmark::DoNotOptimize(macs = sqhoi::bench::RunPeakLoop(KernelVariant::kAvx512Vnni, iters));
  state.counters["GMAC/s"] = benchmark::Counter(double(macs) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VnniPeak);

double MeasureVnniPeak() {
  if (!sqhoi::kernels::KernelVariantSupported(KernelVariant::kAvx512Vnni)) return 0;
  return sqhoi::bench::MeasurePeak(KernelVariant::kAvx512Vnni, 0.5).gmacs_per_s * 1e9;
}

void RegisterAll() {
  const KernelVariant variants[] = {KernelVariant::kScalar, KernelVariant::kAvx2, KernelVariant::kAvx512Vnni,
                                    KernelVariant::kNeonDot};
  for (KernelVariant v : variants) {
    if (!sqhoi::kernels::KernelVariantSupported(v)) continue;
    const std::string vn = sqhoi::kernels::KernelVariantName(v);
    for (const ConvShape& s : kShapes)
      benchmark::RegisterBenchmark(("conv/" + vn + "/" + s.name).c_str(), BM_Conv, v, s)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("resnet18_20convs/" + vn).c_str(), BM_ResNet18Convs, v)->Unit(benchmark::kMillisecond);
    if (sqhoi::kernels::PackedConv2dFilterBytes(v, sqhoi::MakeShape(1, 1, 1, 1)) == 0) continue;
    for (const ConvShape& s : kShapes)
      benchmark::RegisterBenchmark(("conv/" + vn + "-packed/" + s.name).c_str(), BM_ConvPacked, v, s)
          ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("resnet18_20convs/" + vn + "-packed").c_str(), BM_ResNet18ConvsPacked, v)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  g_vnni_peak_macs_per_s = MeasureVnniPeak();
  std::printf("best variant: %s; measured AVX-512 VNNI peak: %.1f GMAC/s (one core)\n",
              sqhoi::kernels::KernelVariantName(sqhoi::kernels::BestKernelVariant()), g_vnni_peak_macs_per_s * 1e-9);
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
