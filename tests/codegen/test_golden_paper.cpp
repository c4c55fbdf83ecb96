// C++ float reference vs the PyTorch fixtures of the paper config
// (tests/fixtures/paper: 3 temporal cases on seeded features, 2 backbone
// frames at 256x256). The 171 MB checkpoint is not committed: ctest's
// python.paper_checkpoint rebuilds it into <build>/paper_model (docs/formats.md);
// without PyTorch this test is skipped. $SQHOI_PAPER_CHECKPOINT overrides the path.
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

TEST(PaperGolden, TemporalCasesAndBackboneFramesMatchPyTorch) {
  const fs::path dir = fs::path(SQHOI_SOURCE_DIR) / "tests/fixtures/paper";
  const char* env = std::getenv("SQHOI_PAPER_CHECKPOINT");
  const fs::path checkpoint = env ? fs::path(env) : fs::path(SQHOI_PAPER_CHECKPOINT_DIR) / "model.safetensors";
  if (!fs::exists(checkpoint)) GTEST_SKIP() << "no paper checkpoint at " << checkpoint << " (needs PyTorch)";
  const Config config = LoadConfig((dir / "config.json").string());
  EXPECT_EQ(config.name, "paper");
  const Graph graph = BuildGraph(config, LoadSafetensors(checkpoint.string()));
  const FloatExecutor exec(graph, &geometry::kHandModel);
  std::vector<std::string> skipped;
  std::vector<TapError> errors = CompareGolden(exec, LoadSafetensors((dir / "golden.safetensors").string()), &skipped);
  EXPECT_EQ(errors.size(), 3u * 15u);  // 3 cases x every tap but backbone.features (input.features replaces it)
  for (const std::string& s : skipped) ADD_FAILURE() << s << " has no C++ tap";
  for (const TapError& e : CompareBackboneGolden(exec, LoadSafetensors((dir / "backbone.safetensors").string())))
    errors.push_back(e);
  double worst = 0;
  for (const TapError& e : errors) {
    EXPECT_LE(e.relative(), 1e-4) << e.case_prefix << e.tensor << ": max abs error " << e.max_abs_error;
    worst = std::max(worst, e.relative());
  }
  std::cout << errors.size() << " taps, worst relative error " << worst << "\n";
}

}  // namespace
}  // namespace sqhoi::codegen
