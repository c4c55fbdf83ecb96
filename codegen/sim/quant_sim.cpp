#include "codegen/sim/quant_sim.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "runtime/op_runner.hpp"
#include "runtime/postprocess.hpp"
#include "runtime/runtime.hpp"

namespace sqhoi::codegen {
namespace {

struct ErrorSums {
  double ref2 = 0, err2 = 0, dot = 0, q2 = 0, max_abs = 0;
};

struct SimContext {
  const TensorMap* taps = nullptr;
  std::map<std::string, ErrorSums>* sums = nullptr;
};

void AfterOp(void* context, const sqhoi::Plan& plan, const sqhoi::Op& op, bool, const uint8_t* arena) {
  auto* c = static_cast<SimContext*>(context);
  const int16_t out = OpOutput(plan, op);
  if (out == kNoTensor) return;
  const sqhoi::TensorDesc& t = plan.tensors[out];
  const auto it = c->taps->find(PlanName(plan, t.name));
  if (it == c->taps->end() || it->second.size() != static_cast<size_t>(t.shape.elements())) return;
  std::vector<float> values(it->second.size());
  if (!DequantizeTensor(plan, arena, out, values.data())) return;
  ErrorSums& s = (*c->sums)[it->first];
  for (size_t i = 0; i < it->second.size(); ++i) {
    const double ref = it->second[i];
    const double deq = values[i];
    s.ref2 += ref * ref;
    s.err2 += (ref - deq) * (ref - deq);
    s.dot += ref * deq;
    s.q2 += deq * deq;
    s.max_abs = std::max(s.max_abs, std::fabs(ref - deq));
  }
}

void Check(const Status& s, const char* what) {
  if (!s.ok())
    throw std::runtime_error(std::string("quantized simulation: ") + what + ": " + s.message + " (expected " +
                             std::to_string(s.expected) + ", found " + std::to_string(s.found) + ")");
}

}  // namespace

std::map<std::string, TensorError> SimulateQuantized(const Package& package, const FloatExecutor& executor,
                                                     ClipSource& source, int32_t max_clips) {
  sqhoi::Plan plan = package.View();
  const auto aligned = [](std::vector<uint8_t>& v) {
    return reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(v.data()) + 63) / 64 * 64);
  };
  std::vector<uint8_t> blob_storage(static_cast<size_t>(plan.blob_bytes) + 64);  // the device blob is 64-aligned too
  uint8_t* blob = aligned(blob_storage);
  std::copy(package.blob.bytes().begin(), package.blob.bytes().end(), blob);
  plan.blob = blob;
  std::vector<uint8_t> storage(static_cast<size_t>(plan.arena_bytes) + 64);
  uint8_t* arena = aligned(storage);
  Runtime runtime;
  Check(runtime.Init(plan, arena, plan.arena_bytes), "Runtime::Init");
  std::map<std::string, ErrorSums> sums;
  SimContext context{nullptr, &sums};
  runtime.set_observer({&AfterOp, &context});

  const Graph& g = executor.graph();
  const int32_t size = plan.config.image_width;
  const size_t frame_bytes = static_cast<size_t>(size) * size * 3;
  const size_t d = static_cast<size_t>(g.d_model);
  CalibrationClip clip;
  for (int32_t k = 0; k < max_clips && source.Next(&clip); ++k) {
    Check(runtime.reset(), "Runtime::reset");
    std::vector<float> features(d * static_cast<size_t>(g.frames), 0.0f);
    for (int32_t f = 0; f < clip.valid; ++f) {
      const uint8_t* pixels = clip.frames.data() + f * frame_bytes;
      TensorMap frame_taps;
      const std::vector<float> feat = executor.RunFrame(pixels, frame_bytes, [&](const TensorInfo& info, const float* x) {
        frame_taps[info.name].assign(x, x + info.elements());
      });
      std::copy(feat.begin(), feat.end(), features.begin() + static_cast<std::ptrdiff_t>(f * d));
      context.taps = &frame_taps;
      Check(runtime.push_frame({pixels, size, size, int64_t{size} * 3, PixelFormat::kRGB8}), "push_frame");
    }
    const TensorMap clip_taps = executor.RunTemporal(features, clip.valid);
    context.taps = &clip_taps;
    Result result;
    Check(runtime.infer(&result), "infer");
  }
  std::map<std::string, TensorError> errors;
  for (const auto& [name, s] : sums) {
    TensorError e;
    e.sqnr_db = s.err2 > 0 ? 10.0 * std::log10(s.ref2 / s.err2) : 200.0;
    e.cosine = s.ref2 > 0 && s.q2 > 0 ? s.dot / std::sqrt(s.ref2 * s.q2) : (s.ref2 == s.q2 ? 1.0 : 0.0);
    e.max_abs = s.max_abs;
    errors[name] = e;
  }
  return errors;
}

}  // namespace sqhoi::codegen
