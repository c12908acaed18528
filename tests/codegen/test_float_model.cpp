// codegen's double model of the bundle against nn's float references: the
// graph runner (agent and detector) and nn::deep_shap.
#include <gtest/gtest.h>

#include "codegen/codegen.hpp"
#include "codegen/float_model.hpp"
#include "nn/export.hpp"
#include "nn/runner.hpp"

namespace jezero::codegen {
namespace {

const std::string kTiny = std::string(JEZERO_SOURCE_DIR) + "/models/fixtures/tiny-random";

TEST(FloatModel, AgentMatchesGraphRunner) {
  const nn::Bundle b = nn::read_bundle(kTiny);
  const auto frames = synthetic_frames(b.arch.image_px, 4, 7);
  for (std::size_t k = 0; k < b.agents.size(); ++k) {
    const FAgent fa = float_agent(b, k);
    const nn::Runner<double> run(b.agents[k].graph, b.agents[k].file);
    for (const FramePair& f : frames) {
      const int px = b.arch.image_px;
      auto chw = [&](const std::vector<std::uint8_t>& hwc) {
        nn::Value<double> v{{1, 3, px, px}, std::vector<double>(hwc.size())};
        for (int c = 0; c < 3; ++c)
          for (int p = 0; p < px * px; ++p)
            v.data[static_cast<std::size_t>(c * px * px + p)] =
                hwc[static_cast<std::size_t>(p * 3 + c)] / 255.0;
        return v;
      };
      const auto out = run.run({{nn::kFrameT, chw(f.t)}, {nn::kFramePrev, chw(f.prev)}});
      const FAgentTrace t = run_agent(fa, f.t.data(), f.prev.data());
      for (std::size_t i = 0; i < t.features().size(); ++i)
        EXPECT_NEAR(t.features()[i], out.at(nn::kFeatures).data[i], 1e-9);
      for (std::size_t i = 0; i < t.actions().size(); ++i)
        EXPECT_NEAR(t.actions()[i], out.at(nn::kActions).data[i], 1e-9);
    }
  }
}

TEST(FloatModel, ShapMatchesNnDeepShapAndDetectorMatchesRunner) {
  const nn::Bundle b = nn::read_bundle(kTiny);
  const FAgent fa = float_agent(b, 1);
  const nn::Mlp<double> head = nn::actor_head_from_graph(b.agents[1].graph, b.agents[1].file);
  const FDetector fd = float_detector(b, 0);
  const nn::Runner<double> det(b.detectors[0].graph, b.detectors[0].file);
  // The fixture's detectors read the SHAP rows, then their change since the
  // matrix of the j before.
  ASSERT_TRUE(b.detector_reads_change);
  std::vector<double> phi_before(48, 0.0);
  for (int j = 0; j < 3; ++j) {
    std::vector<double> x(16);
    nn::Vec<double> xv(16);
    for (int i = 0; i < 16; ++i)
      xv(i) = x[static_cast<std::size_t>(i)] = 0.3 * std::sin(i + 3.0 * j);
    const auto phi = run_shap(fa, x, b.agents[1].background, nullptr);
    const nn::Mat<double> expect = nn::deep_shap(head, xv, b.agents[1].background);
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 16; ++i)
        EXPECT_NEAR(phi[static_cast<std::size_t>(a * 16 + i)], expect(a, i), 1e-12);
    std::vector<double> rows = phi;
    for (std::size_t i = 0; i < phi.size(); ++i) rows.push_back(phi[i] - phi_before[i]);
    phi_before = phi;
    nn::Value<double> s{{6, 1, 16}, rows};
    EXPECT_NEAR(run_detector(fd, rows), det.run({{nn::kShapInput, s}}).at(nn::kAttackProb).data[0],
                1e-9);
  }
}

}  // namespace
}  // namespace jezero::codegen
