// C++ float reference vs the committed PyTorch fixtures of the edge config
// (tests/fixtures/edge, written by export.py): every tap of every case, the
// backbone stage by stage, and the streaming executor against the same taps.
// Error metric per tap: max |cpp - torch| / max |torch|; tolerance 1e-4.
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "codegen/float_reference/golden.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "sqhoi_generated/hand_model_data.hpp"
#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

namespace fs = std::filesystem;
constexpr double kTolerance = 1e-4;

// $SQHOI_FIXTURES overrides tests/fixtures (to check freshly regenerated fixtures).
fs::path EdgeDir() {
  if (const char* root = std::getenv("SQHOI_FIXTURES")) return fs::path(root) / "edge";
  return fs::path(SQHOI_SOURCE_DIR) / "tests/fixtures/edge";
}

class EdgeGolden : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new Config(LoadConfig((EdgeDir() / "config.json").string()));
    graph_ = new Graph(BuildGraph(*config_, LoadSafetensors((EdgeDir() / "model.safetensors").string())));
    golden_ = new Safetensors(LoadSafetensors((EdgeDir() / "golden.safetensors").string()));
  }
  static void TearDownTestSuite() {
    delete golden_;
    delete graph_;
    delete config_;
  }
  static Config* config_;
  static Graph* graph_;
  static Safetensors* golden_;
};
Config* EdgeGolden::config_ = nullptr;
Graph* EdgeGolden::graph_ = nullptr;
Safetensors* EdgeGolden::golden_ = nullptr;

double ExpectWithinTolerance(const std::vector<TapError>& errors) {
  EXPECT_FALSE(errors.empty());
  double worst = 0;
  for (const TapError& e : errors) {
    EXPECT_LE(e.relative(), kTolerance) << e.case_prefix << e.tensor << ": max abs error " << e.max_abs_error
                                        << " at scale " << e.scale;
    worst = std::max(worst, e.relative());
  }
  return worst;
}

TEST_F(EdgeGolden, EveryTapOfEveryCaseMatchesPyTorch) {
  const FloatExecutor exec(*graph_, &geometry::kHandModel);
  std::vector<std::string> skipped;
  const auto errors = CompareGolden(exec, *golden_, &skipped);
  EXPECT_EQ(errors.size(), 3u * 16u);  // 3 cases x every fixture tap, joints included
  std::cout << errors.size() << " taps, worst relative error " << ExpectWithinTolerance(errors) << "\n";
  for (const std::string& s : skipped) ADD_FAILURE() << s << " has no C++ tap";
}

// frame0.stem / frame0.layer{1..4} are NCHW [C, h, w]; the C++ taps are NHWC.
TEST_F(EdgeGolden, BackboneStagesOfFrameZeroMatchPyTorch) {
  const Safetensors layers = LoadSafetensors((EdgeDir() / "backbone_layers.safetensors").string());
  const StTensor& clip = golden_->at("case0.input.clip");
  const FloatExecutor exec(*graph_, &geometry::kHandModel);
  const size_t frame_bytes = static_cast<size_t>(graph_->tensor("frame").elements());
  TensorMap taps;
  exec.RunFrame(clip.u8.data(), frame_bytes,
                [&](const TensorInfo& info, const float* data) { taps[info.name].assign(data, data + info.elements()); });
  const std::vector<std::pair<std::string, std::string>> stages = {
      {"frame0.stem", "backbone.maxpool"},       {"frame0.layer1", "backbone.layer1.1"},
      {"frame0.layer2", "backbone.layer2.1"},    {"frame0.layer3", "backbone.layer3.1"},
      {"frame0.layer4", "backbone.layer4.1"}};
  std::vector<TapError> errors;
  for (const auto& [torch_name, tap] : stages) {
    const StTensor& t = layers.at(torch_name);
    ASSERT_EQ(t.shape.size(), 3u) << torch_name;
    const int64_t C = t.shape[0], H = t.shape[1], W = t.shape[2];
    EXPECT_EQ(graph_->tensor(tap).shape, std::vector<int32_t>({int32_t(H), int32_t(W), int32_t(C)})) << tap;
    std::vector<float> nhwc(t.f32.size());
    for (int64_t c = 0; c < C; ++c)
      for (int64_t y = 0; y < H; ++y)
        for (int64_t x = 0; x < W; ++x) nhwc[(y * W + x) * C + c] = t.f32[(c * H + y) * W + x];
    errors.push_back(MeasureTap("frame0.", tap, taps.at(tap), nhwc, layers.source));
  }
  std::cout << "backbone stages, worst relative error " << ExpectWithinTolerance(errors) << "\n";
}

// Streaming only the present frames (the ring never sees the black padding)
// gives PyTorch's taps; rows that belong to padding frames are not compared.
TEST_F(EdgeGolden, StreamingThePresentFramesMatchesPyTorch) {
  const FloatExecutor exec(*graph_, &geometry::kHandModel);
  const size_t frame_bytes = static_cast<size_t>(graph_->tensor("frame").elements());
  const int32_t d = config_->d_model;
  std::vector<TapError> errors;
  for (const std::string& p : GoldenCases(*golden_)) {
    const int32_t valid = golden_->at(p + "input.valid").i32.at(0);
    const StTensor& clip = golden_->at(p + "input.clip");
    FloatStream stream(exec);
    for (int32_t f = 0; f < valid; ++f) stream.PushFrame(clip.u8.data() + f * frame_bytes, frame_bytes);
    const TensorMap out = stream.Infer();
    for (const char* tap : {"t_img", "t_geo", "theta_raw", "theta", "hand_encoder.out", "t_verb", "x_geo",
                            "hand_params", "joints", "inter_decoder.out", "noun_logits", "verb_logits", "action_logits"})
      errors.push_back(MeasureTap(p, tap, out.at(tap), golden_->f32(p + tap), golden_->source));
    // x_app rows of present frames only.
    const std::vector<float>& x_app = golden_->f32(p + "x_app");
    errors.push_back(MeasureTap(p, "x_app[:valid]", {out.at("x_app").begin(), out.at("x_app").begin() + valid * d},
                                {x_app.begin(), x_app.begin() + valid * d}, golden_->source));
  }
  std::cout << errors.size() << " streamed taps, worst relative error " << ExpectWithinTolerance(errors) << "\n";
}

}  // namespace
}  // namespace sqhoi::codegen
