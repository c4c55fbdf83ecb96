// The float executor on a tiny random network: graph well-formed, taps for
// every node, BN folding equal to conv-then-BN, masking rules, padding
// independence, and streaming equal to the offline clip.
#include <cmath>
#include <set>

#include "codegen/float_reference/float_executor.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

class FloatExecutorTest : public ::testing::Test {
 protected:
  FloatExecutorTest()
      : config_(testing::TinyConfig()),
        checkpoint_(testing::RandomCheckpoint(config_, 7)),
        graph_(BuildGraph(config_, checkpoint_)),
        exec_(graph_) {}

  size_t FrameBytes() const { return size_t(config_.image_size) * config_.image_size * 3; }

  std::vector<uint8_t> Frames(int count, uint32_t seed) const {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(0, 255);
    std::vector<uint8_t> v(FrameBytes() * count);
    for (auto& x : v) x = static_cast<uint8_t>(u(rng));
    return v;
  }

  // Clip of T frames: the given frames first, then `pad_value` padding frames.
  std::vector<uint8_t> Clip(const std::vector<uint8_t>& frames, uint8_t pad_value) const {
    std::vector<uint8_t> clip(FrameBytes() * config_.frames, pad_value);
    std::copy(frames.begin(), frames.end(), clip.begin());
    return clip;
  }

  Config config_;
  Safetensors checkpoint_;
  Graph graph_;
  FloatExecutor exec_;
};

void ExpectNear(const std::vector<float>& a, const std::vector<float>& b, float tol, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  float scale = 1e-6f, worst = 0.0f;
  for (size_t i = 0; i < a.size(); ++i) {
    scale = std::max(scale, std::fabs(b[i]));
    worst = std::max(worst, std::fabs(a[i] - b[i]));
  }
  EXPECT_LE(worst, tol * scale) << what;
}

const std::vector<std::string> kOutputs = {"action_logits", "verb_logits", "noun_logits", "theta", "hand_params"};

TEST_F(FloatExecutorTest, GraphIsTopologicallyOrderedWithOneWriterPerTensor) {
  for (const Subgraph* sg : {&graph_.backbone, &graph_.temporal}) {
    std::set<std::string> ready(sg->inputs.begin(), sg->inputs.end());
    for (const Node& n : sg->nodes) {
      for (const std::string& in : n.inputs) {
        const TensorInfo& t = graph_.tensor(in);
        const bool constant = t.kind == TensorKind::kWeight || t.kind == TensorKind::kConstant;
        EXPECT_TRUE(constant || ready.count(in)) << n.output << " reads " << in << " before it is written";
        if (constant) {
          EXPECT_EQ(static_cast<int64_t>(t.data.size()), t.elements()) << in;
        }
      }
      EXPECT_TRUE(ready.insert(n.output).second) << n.output << " written twice";
      EXPECT_EQ(graph_.tensor(n.output).kind, TensorKind::kActivation);
    }
    for (const std::string& out : sg->outputs) EXPECT_TRUE(ready.count(out)) << out;
  }
  EXPECT_EQ(graph_.backbone.outputs, std::vector<std::string>{"feat_proj"});
  EXPECT_EQ(graph_.tensor("hand_params").shape, std::vector<int32_t>({8, 2, 61}));
  EXPECT_EQ(graph_.tensor("backbone.conv1.folded_weight").shape, std::vector<int32_t>({4, 7, 7, 3}));
}

TEST_F(FloatExecutorTest, DescribeGraphListsEveryNodeWithShapeAndInputs) {
  const std::string text = DescribeGraph(graph_);
  EXPECT_NE(text.find("backbone conv2d backbone.conv1 [16,16,4] <- backbone.input backbone.conv1.folded_weight "
                      "backbone.conv1.folded_bias\n"),
            std::string::npos);
  EXPECT_NE(text.find("temporal attention geo_decoder.layers.1.cross_attn.attention [4,16] <-"), std::string::npos);
  EXPECT_NE(text.find("nodes " + std::to_string(graph_.backbone.nodes.size()) + " + "), std::string::npos);
  EXPECT_EQ(text, DescribeGraph(graph_));
}

TEST_F(FloatExecutorTest, TapsReportEveryNodeOutputInOrderWithItsShape) {
  std::vector<std::string> seen;
  const auto frame = Frames(1, 1);
  exec_.RunFrame(frame.data(), frame.size(), [&](const TensorInfo& info, const float* data) {
    seen.push_back(info.name);
    EXPECT_NE(data, nullptr);
  });
  ASSERT_EQ(seen.size(), graph_.backbone.nodes.size());
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], graph_.backbone.nodes[i].output);
  const TensorMap out = exec_.RunTemporal(std::vector<float>(8 * 16, 0.1f), 8);
  for (const Node& n : graph_.temporal.nodes) {
    ASSERT_TRUE(out.count(n.output)) << n.output;
    EXPECT_EQ(static_cast<int64_t>(out.at(n.output).size()), graph_.tensor(n.output).elements()) << n.output;
  }
}

TEST_F(FloatExecutorTest, FoldedConv1EqualsConvThenBatchNormThenReluFromTheCheckpoint) {
  const auto frame = Frames(1, 2);
  std::vector<float> conv1;
  exec_.RunFrame(frame.data(), frame.size(), [&](const TensorInfo& info, const float* data) {
    if (info.name == "backbone.conv1") conv1.assign(data, data + info.elements());
  });
  const int S = config_.image_size, O = 4, H = (S - 1) / 2 + 1;
  const auto& w = checkpoint_.f32("backbone.conv1.weight");  // OIHW
  const auto& g = checkpoint_.f32("backbone.bn1.weight");
  const auto& b = checkpoint_.f32("backbone.bn1.bias");
  const auto& m = checkpoint_.f32("backbone.bn1.running_mean");
  const auto& v = checkpoint_.f32("backbone.bn1.running_var");
  std::vector<float> expected(size_t(H) * H * O);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < H; ++x)
      for (int o = 0; o < O; ++o) {
        double acc = 0;
        for (int c = 0; c < 3; ++c)
          for (int ky = 0; ky < 7; ++ky)
            for (int kx = 0; kx < 7; ++kx) {
              const int iy = 2 * y - 3 + ky, ix = 2 * x - 3 + kx;
              if (iy < 0 || iy >= S || ix < 0 || ix >= S) continue;  // zero padding after normalization
              const double px = (frame[(iy * S + ix) * 3 + c] / 255.0 - config_.mean[c]) / config_.std[c];
              acc += px * w[((o * 3 + c) * 7 + ky) * 7 + kx];
            }
        const double bn = (acc - m[o]) / std::sqrt(double(v[o]) + 1e-5) * g[o] + b[o];
        expected[(y * H + x) * O + o] = static_cast<float>(std::max(bn, 0.0));
      }
  ExpectNear(conv1, expected, 1e-5f, "backbone.conv1");
}

TEST_F(FloatExecutorTest, OutputsDoNotDependOnPaddingFrames) {
  const auto frames = Frames(3, 3);
  const TensorMap a = exec_.RunClip(Clip(frames, 0).data(), FrameBytes() * 8, 3);
  const TensorMap b = exec_.RunClip(Clip(frames, 200).data(), FrameBytes() * 8, 3);
  for (const auto& name : kOutputs) EXPECT_EQ(a.at(name), b.at(name)) << name;
  EXPECT_NE(a.at("clip.features"), b.at("clip.features"));  // the padding did change the features
  // ... and valid matters: the same clip read as fully present differs.
  const TensorMap c = exec_.RunClip(Clip(frames, 200).data(), FrameBytes() * 8, 8);
  EXPECT_NE(b.at("action_logits"), c.at("action_logits"));
}

// Split token rows only reorganize the float math (per-row LayerNorm and
// elementwise adds, per part): every output and every shared tap is the same
// number, for a full and a warm-up clip; the options follow from the names.
TEST_F(FloatExecutorTest, SplitTokenRowsGiveTheSameFloatNumbers) {
  GraphOptions split;
  split.split_token_rows = true;
  const Graph g = BuildGraph(config_, checkpoint_, split);
  const FloatExecutor exec(g);
  for (const int32_t valid : {config_.frames, 3}) {
    const auto frames = Frames(valid, 11);
    const TensorMap a = exec_.RunClip(Clip(frames, 0).data(), FrameBytes() * config_.frames, valid);
    const TensorMap b = exec.RunClip(Clip(frames, 0).data(), FrameBytes() * config_.frames, valid);
    for (const auto& name : kOutputs) EXPECT_EQ(a.at(name), b.at(name)) << name;
    for (const char* name : {"t_img", "x_app", "t_verb", "x_geo", "app_encoder.layers.0.norm1",
                             "hand_encoder.layers.1.norm2", "app_encoder.layers.1.self_attn.out_proj"})
      EXPECT_EQ(a.at(name), b.at(name)) << name;
    EXPECT_EQ(b.count("app_encoder.input"), 0u);
    EXPECT_EQ(b.at("app_encoder.layers.0.residual1.token").size(), static_cast<size_t>(config_.d_model));
  }
  std::vector<std::string> names;
  for (const auto& [name, info] : g.tensors) names.push_back(name);
  EXPECT_TRUE(GraphOptionsOfTensors(names).split_token_rows);
  names.clear();
  for (const auto& [name, info] : graph_.tensors) names.push_back(name);
  EXPECT_FALSE(GraphOptionsOfTensors(names).split_token_rows);
}

TEST_F(FloatExecutorTest, GeometricQueryWithNoPresentFrameGetsZeroCrossAttention) {
  const TensorMap out = exec_.RunTemporal(std::vector<float>(8 * 16, 0.3f), 1);
  for (const char* layer : {"geo_decoder.layers.0", "geo_decoder.layers.1"}) {
    const auto& attn = out.at(std::string(layer) + ".cross_attn.attention");  // [N=4, 16]
    bool row0_nonzero = false;
    for (int c = 0; c < 16; ++c) row0_nonzero |= attn[c] != 0.0f;
    EXPECT_TRUE(row0_nonzero) << layer;  // segment 0 sees frame 0
    for (int n = 1; n < 4; ++n)
      for (int c = 0; c < 16; ++c) EXPECT_EQ(attn[n * 16 + c], 0.0f) << layer << " segment " << n;
    // out_proj of a zero attention output is exactly its bias.
    const auto& proj = out.at(std::string(layer) + ".cross_attn.out_proj");
    const auto& bias = graph_.tensor(std::string(layer) + ".cross_attn.out_proj.bias").data;
    for (int c = 0; c < 16; ++c) EXPECT_EQ(proj[3 * 16 + c], bias[c]);
  }
}

TEST_F(FloatExecutorTest, StreamingEqualsOfflineClipDuringWarmUpAndAfterWrapAround) {
  const auto frames = Frames(13, 4);
  FloatStream stream(exec_);
  EXPECT_THROW(stream.Infer(), std::logic_error);
  for (int f = 0; f < 13; ++f) {
    stream.PushFrame(frames.data() + f * FrameBytes(), FrameBytes());
    const int count = f + 1;
    if (count != 1 && count != 3 && count != 8 && count != 13) continue;
    const int valid = std::min(count, 8), first = count - valid;
    const std::vector<uint8_t> recent(frames.begin() + first * FrameBytes(), frames.begin() + count * FrameBytes());
    const TensorMap offline = exec_.RunClip(Clip(recent, 0).data(), FrameBytes() * 8, valid);
    const TensorMap streamed = stream.Infer();
    for (const auto& name : kOutputs) ExpectNear(streamed.at(name), offline.at(name), 1e-6f, name + " after " + std::to_string(count));
  }
  EXPECT_EQ(stream.count(), 13);
}

TEST_F(FloatExecutorTest, RejectsBadInputSizesAndValid) {
  const auto frame = Frames(1, 5);
  EXPECT_THROW(exec_.RunFrame(frame.data(), frame.size() - 1), std::invalid_argument);
  EXPECT_THROW(exec_.RunTemporal(std::vector<float>(8 * 16), 0), std::invalid_argument);
  EXPECT_THROW(exec_.RunTemporal(std::vector<float>(8 * 16), 9), std::invalid_argument);
  EXPECT_THROW(exec_.RunTemporal(std::vector<float>(7 * 16), 8), std::invalid_argument);
  const auto clip = Frames(8, 6);
  EXPECT_THROW(exec_.RunClip(clip.data(), clip.size() - 3, 8), std::invalid_argument);
}

TEST(GraphBuilder, RejectsACheckpointThatDoesNotMatchTheConfig) {
  const Config c = testing::TinyConfig();
  Safetensors st = testing::RandomCheckpoint(c, 1);
  st.tensors.erase("hand_mlp.fc2.weight");
  testing::ExpectLoadError([&] { BuildGraph(c, st); }, {"hand_mlp.fc2.weight", "missing"});
}

TEST(AttentionMask, KeyPaddingKeepsLeadingTokensAndBlockMaskKeepsWindowsOfPresentFrames) {
  const auto pad = AttentionMask(graph::Attention{1, MaskKind::kKeyPadding, 1, 1}, 2, 5, 2);
  EXPECT_EQ(pad, std::vector<uint8_t>({1, 1, 1, 0, 0, 1, 1, 1, 0, 0}));
  const auto block = AttentionMask(graph::Attention{1, MaskKind::kBlock, 0, 2}, 3, 6, 3);
  EXPECT_EQ(block, std::vector<uint8_t>({1, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(AttentionMask(graph::Attention{}, 2, 2, 1), std::vector<uint8_t>(4, 1));
}

}  // namespace
}  // namespace sqhoi::codegen
