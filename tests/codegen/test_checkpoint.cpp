// The checkpoint validator names every missing, unexpected, mistyped or
// misshapen tensor against what the config implies.
#include <limits>

#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

using testing::ExpectLoadError;

TEST(Checkpoint, ExpectedNamesFollowTheStateDictLayout) {
  const Config c = testing::TinyConfig();
  const auto spec = ExpectedCheckpoint(c);
  EXPECT_EQ(spec.at("backbone.conv1.weight"), std::vector<int64_t>({4, 3, 7, 7}));
  EXPECT_EQ(spec.at("backbone.layer1.1.conv2.weight"), std::vector<int64_t>({4, 4, 3, 3}));
  EXPECT_FALSE(spec.count("backbone.layer1.0.downsample.0.weight"));  // 4 -> 4, stride 1
  EXPECT_EQ(spec.at("backbone.layer2.0.downsample.0.weight"), std::vector<int64_t>({8, 4, 1, 1}));
  EXPECT_EQ(spec.at("backbone.layer3.0.downsample.1.running_var"), std::vector<int64_t>({8}));  // stride 2
  EXPECT_EQ(spec.at("feat_proj.weight"), std::vector<int64_t>({16, 12}));
  EXPECT_EQ(spec.at("geo_decoder.query"), std::vector<int64_t>({4, 16}));
  EXPECT_EQ(spec.at("geo_decoder.layers.1.cross_attn.out_proj.bias"), std::vector<int64_t>({16}));
  EXPECT_EQ(spec.at("sq_head.weight"), std::vector<int64_t>({11, 64}));
  EXPECT_EQ(spec.at("hand_mlp.fc3.weight"), std::vector<int64_t>({2 * 2 * 61, 16}));
  EXPECT_EQ(spec.at("noun_head.weight"), std::vector<int64_t>({2, 27}));
  EXPECT_EQ(spec.at("verb_head.weight"), std::vector<int64_t>({3, 32}));
  EXPECT_EQ(spec.at("action_mlp.fc3.weight"), std::vector<int64_t>({4, 16}));
  EXPECT_EQ(spec.at("app_encoder.layers.1.ffn.fc1.weight"), std::vector<int64_t>({24, 16}));
  EXPECT_FALSE(spec.count("backbone.bn1.num_batches_tracked"));
  EXPECT_FALSE(spec.count("app_encoder.layers.2.norm1.weight"));
  EXPECT_NO_THROW(ValidateCheckpoint(testing::RandomCheckpoint(c, 1), c));
}

TEST(Checkpoint, NoFeatProjWhenWidthEqualsDModel) {
  Config c = testing::TinyConfig();
  c.backbone_widths[3] = c.d_model;
  EXPECT_FALSE(ExpectedCheckpoint(c).count("feat_proj.weight"));
}

// Values quantization cannot take are named by tensor and element, so codegen
// stops before writing a package with a zero scale or a NaN bias.
TEST(CheckpointRejects, NanInfDenormalAndNegativeVariance) {
  const Config c = testing::TinyConfig();
  const struct {
    const char* tensor;
    size_t element;
    float value;
    const char* problem;
  } cases[] = {
      {"backbone.conv1.weight", 5, std::numeric_limits<float>::quiet_NaN(), "is not finite"},
      {"app_encoder.layers.0.ffn.fc1.bias", 2, std::numeric_limits<float>::infinity(), "is not finite"},
      {"backbone.layer1.0.conv1.weight", 7, 1e-40f, "is denormal"},
      {"backbone.bn1.running_var", 1, -0.5f, "is a negative variance"},
  };
  for (const auto& k : cases) {
    Safetensors st = testing::RandomCheckpoint(c, 1);
    st.tensors.at(k.tensor).f32.at(k.element) = k.value;
    ExpectLoadError([&] { ValidateCheckpoint(st, c); },
                    {std::string("tensor '") + k.tensor + "': element " + std::to_string(k.element), k.problem});
  }
  Safetensors st = testing::RandomCheckpoint(c, 1);
  st.tensors.at("backbone.conv1.weight").f32.at(0) = -0.5f;  // a negative weight is fine
  EXPECT_NO_THROW(ValidateCheckpoint(st, c));
}

TEST(CheckpointRejects, MissingTensor) {
  const Config c = testing::TinyConfig();
  Safetensors st = testing::RandomCheckpoint(c, 1);
  st.tensors.erase("inter_decoder.layers.0.norm3.bias");
  ExpectLoadError([&] { ValidateCheckpoint(st, c); },
                  {"random.safetensors", "tensor 'inter_decoder.layers.0.norm3.bias': missing", "[16]"});
}

TEST(CheckpointRejects, UnexpectedTensor) {
  const Config c = testing::TinyConfig();
  Safetensors st = testing::RandomCheckpoint(c, 1);
  st.tensors["backbone.fc.weight"] = MakeF32({1}, {0});
  ExpectLoadError([&] { ValidateCheckpoint(st, c); }, {"tensor 'backbone.fc.weight': unexpected for config 'tiny'"});
}

TEST(CheckpointRejects, WrongShapeNamingExpectedAndFound) {
  const Config c = testing::TinyConfig();
  Safetensors st = testing::RandomCheckpoint(c, 1);
  st.tensors["sq_head.weight"] = MakeF32({11, 60}, std::vector<float>(660));
  ExpectLoadError([&] { ValidateCheckpoint(st, c); },
                  {"tensor 'sq_head.weight'", "expected shape [11,64]", "found [11,60]"});
}

TEST(CheckpointRejects, WrongDtype) {
  const Config c = testing::TinyConfig();
  Safetensors st = testing::RandomCheckpoint(c, 1);
  StTensor t;
  t.dtype = StDType::kI32;
  t.shape = {4};
  t.i32 = {0, 0, 0, 0};
  st.tensors["backbone.bn1.weight"] = t;
  ExpectLoadError([&] { ValidateCheckpoint(st, c); }, {"tensor 'backbone.bn1.weight'", "expected dtype F32, found I32"});
}

TEST(CheckpointRejects, CheckpointOfAnotherConfig) {
  const Config c = testing::TinyConfig();
  Config other = c;
  other.layers = 1;
  ExpectLoadError([&] { ValidateCheckpoint(testing::RandomCheckpoint(other, 1), c); },
                  {"problems", "layers.1", "missing"});
}

}  // namespace
}  // namespace sqhoi::codegen
