// An agent flown as an ensemble of its draws (trainer/ensemble.hpp,
// VisionPolicy): the band flies the mean of the networks' actions, DeepSHAP
// sees the first network's features, and assembling refuses draws that
// could not fly the same frame pair.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "nn/onnx_io.hpp"
#include "sim/landing_env.hpp"
#include "sim/terrain.hpp"
#include "tests/trainer/shipped_world.hpp"
#include "trainer/arch_from_scenario.hpp"
#include "trainer/ensemble.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {
namespace {

namespace fs = std::filesystem;

using World = test::ShippedWorld;
World& world() { return test::shipped_world(); }

nn::Actor<float> random_actor(const nn::ArchSpec& arch, std::uint64_t seed) {
  nn::Actor<float> a(arch);
  nn::Rng rng(seed);
  a.init(rng);
  return a;
}

// What `actor` does on the env's current frame pair.
std::array<float, 3> action_of(nn::Actor<float>& actor, const sim::LandingEnv& env,
                               std::vector<float>* features = nullptr) {
  FrameActor run(env.scenario().camera.image_px);
  run.run(actor, env.observation().current.ptr<std::uint8_t>(),
          env.observation().previous.ptr<std::uint8_t>());
  if (features) *features = run.features();
  return {run.action()[0], run.action()[1], run.action()[2]};
}

TEST(Ensemble, BandFliesTheMeanOfItsNetworksAndExplainsTheFirst) {
  World& w = world();
  const nn::ArchSpec arch = arch_from_scenario(w.sc);
  std::vector<nn::Actor<float>> actors{random_actor(arch, 1), random_actor(arch, 2),
                                       random_actor(arch, 3)};
  std::vector<std::vector<nn::Actor<float>>> ensembles(3);
  ensembles[1] = {random_actor(arch, 12), random_actor(arch, 22)};
  VisionPolicy policy(actors, w.sc.camera.image_px, ensembles);
  VisionPolicy single(actors, w.sc.camera.image_px);
  sim::LanderState s;
  s.p_m = {40.0, -25.0, 200.0};  // agent 2's band
  s.v_mps = {1.0, 0.5, -8.0};
  s.mass_kg = w.sc.lander.wet_mass_kg - 150.0;
  w.env.reset_to(s, 40.0);
  ASSERT_EQ(w.env.agent(), 2);
  const Eigen::Vector3d got = policy.act(w.env);
  std::vector<float> first;
  const auto a0 = action_of(actors[1], w.env, &first);
  const auto a1 = action_of(ensembles[1][0], w.env);
  const auto a2 = action_of(ensembles[1][1], w.env);
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_DOUBLE_EQ(got[i], (double{a0[u]} + a1[u] + a2[u]) / 3.0) << i;
  }
  EXPECT_EQ(policy.last_features(), first);  // what DeepSHAP explains
  EXPECT_NE(got, single.act(w.env));         // the draws do move the action
  // A band without draws flies its network alone.
  s.p_m = {10.0, 5.0, 20.0};
  s.v_mps = {0.0, 0.0, -2.0};
  w.env.reset_to(s, 40.0);
  ASSERT_EQ(w.env.agent(), 3);
  const auto a3 = action_of(actors[2], w.env);
  const Eigen::Vector3d alone = policy.act(w.env);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(alone[i], double{a3[static_cast<std::size_t>(i)]});
  EXPECT_THROW(VisionPolicy(actors, w.sc.camera.image_px, {{}}), std::invalid_argument);
}

class EnsembleAssembly : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / "jezero_ensemble_assembly";
    fs::remove_all(root_);
    const nn::ArchSpec arch = arch_from_scenario(world().sc);
    for (std::uint64_t s : {1, 2, 3}) {
      nn::Bundle b = nn::make_random_bundle(arch, s, 3, 8);
      nn::write_bundle(dir(s), b);
    }
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path dir(std::uint64_t s) const { return root_ / ("b" + std::to_string(s)); }
  std::string error(const std::vector<EnsembleDraw>& draws) {
    try {
      assemble_ensemble(dir(1), draws);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path root_;
};

TEST_F(EnsembleAssembly, AddsTheDrawsNetworksBesideTheBase) {
  nn::Bundle e = assemble_ensemble(dir(1), {{2, dir(2)}, {2, dir(3)}, {3, dir(2)}});
  const nn::Bundle base = nn::read_bundle(dir(1)), two = nn::read_bundle(dir(2));
  EXPECT_EQ(e.agents[0].networks(), 1);
  ASSERT_EQ(e.agents[1].networks(), 3);
  EXPECT_EQ(e.agents[1].ensemble[0].file, "agent2_draw2.onnx");
  EXPECT_EQ(e.agents[1].ensemble[1].file, "agent2_draw3.onnx");
  EXPECT_EQ(e.agents[2].ensemble[0].file, "agent3_draw2.onnx");
  EXPECT_EQ(nn::to_onnx_bytes(e.agents[1].ensemble[0].graph),
            nn::to_onnx_bytes(two.agents[1].graph));
  // The base's own network, background and detector stay.
  EXPECT_EQ(nn::to_onnx_bytes(e.agents[1].graph), nn::to_onnx_bytes(base.agents[1].graph));
  EXPECT_EQ(e.agents[1].background.features, base.agents[1].background.features);
  EXPECT_EQ(nn::to_onnx_bytes(e.detectors[0].graph), nn::to_onnx_bytes(base.detectors[0].graph));
  const fs::path out = root_ / "ensemble";
  nn::write_bundle(out, e);
  EXPECT_EQ(nn::read_bundle(out).agents[1].networks(), 3);
  // An ensemble is not a draw: its networks' own bundles are.
  EXPECT_NE(error({{2, out}}).find("itself an ensemble"), std::string::npos);
}

TEST_F(EnsembleAssembly, RefusesWhatCouldNotFlyTheSameFramePair) {
  EXPECT_NE(error({{2, dir(1)}}).find("the base bundle's own agent 2"), std::string::npos);
  EXPECT_NE(
      error({{2, dir(2)}, {2, dir(2)}}).find("already in the ensemble (as agent2_draw2.onnx)"),
      std::string::npos);
  EXPECT_NE(error({{4, dir(2)}}).find("agent 4 is not in the base bundle"), std::string::npos);
  // Another frame gap: the draw read another pair of frames in training.
  nn::Bundle gap = nn::make_random_bundle(arch_from_scenario(world().sc), 4, 3, 8, {1, 5});
  nn::write_bundle(dir(4), gap);
  const std::string g = error({{2, dir(4)}});
  EXPECT_NE(g.find("agents[1].frame_gap_steps"), std::string::npos) << g;
  EXPECT_NE(g.find(dir(4).string()), std::string::npos) << g;
  // Other networks.
  nn::ArchSpec wide = arch_from_scenario(world().sc);
  wide.actor_hidden = {32, 32};
  nn::Bundle other = nn::make_random_bundle(wide, 5, 3, 8);
  nn::write_bundle(dir(5), other);
  EXPECT_NE(error({{2, dir(5)}}).find("arch"), std::string::npos);
}

TEST(EnsembleDrawParse, ReadsAgentColonBundle) {
  const EnsembleDraw d = parse_ensemble_draw("2:runs/d2/bundle", "--add");
  EXPECT_EQ(d.agent, 2);
  EXPECT_EQ(d.bundle, fs::path("runs/d2/bundle"));
  for (const char* bad : {"runs/d2/bundle", "x:runs", "2:", ":runs", "123:runs"}) {
    try {
      parse_ensemble_draw(bad, "--add");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--add"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace jezero::trainer
