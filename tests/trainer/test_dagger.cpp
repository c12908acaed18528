// DAgger's on-policy flights (trainer/dagger.hpp): every step the vision
// agent flies in its band is stored once with the baseline's label for the
// state actually visited, and the episode ends where the band does.
#include <gtest/gtest.h>

#include "nn/networks.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/terrain.hpp"
#include "tests/trainer/shipped_world.hpp"
#include "trainer/arch_from_scenario.hpp"
#include "trainer/dagger.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {
namespace {

using World = test::ShippedWorld;
World& world() { return test::shipped_world(); }

TEST(Dagger, LabelsEveryVisitedStateWithTheBaselineAndStopsAtTheBand) {
  World& w = world();
  nn::Actor<float> actor(arch_from_scenario(w.sc));
  nn::Rng init(3);
  actor.init(init);
  const sim::BaselineController expert(w.sc, w.env.dynamics());
  BandData data;
  data.frames = FrameSet(w.sc.camera.image_px, kEstimatorTargets);
  // Agent 3's band from 25 m: short flights; the expert flies every step
  // (share 1), so each label must equal the action flown.
  sim::LanderState s0;
  s0.p_m = {3.0, -2.0, 25.0};
  s0.v_mps = {0.5, 0.0, -2.0};
  s0.mass_kg = w.sc.lander.wet_mass_kg - 200.0;
  nn::Rng rng(5);
  const OnPolicyFlights out = fly_and_label(
      w.env, 3, actor, expert, 1.0, 2, [&](int) { w.env.reset_to(s0, 40.0); }, data, rng);
  ASSERT_GT(out.steps, 2);
  EXPECT_EQ(data.frames.samples(), out.steps);
  EXPECT_EQ(static_cast<int>(data.steps.size()), out.steps);
  int ended = 0;
  for (const auto& [name, n] : out.outcomes) ended += n;
  EXPECT_EQ(ended, 2);
  // The expert flies the same state twice: the two flights are identical.
  ASSERT_EQ(out.steps % 2, 0);
  for (const DemoStep& d : data.steps) {
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(d.action[a], d.expert_action[a]);
  }
  // The first label is the baseline's action at the start state.
  const Eigen::Vector3d a0 = expert.action(s0, 40.0).cwiseMax(-1).cwiseMin(1);
  for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(data.steps[0].expert_action[a], a0[a]);
  // Targets are the true state of each sample, scaled for band 3.
  float t0[kEstimatorTargets];
  encode_estimator_targets(w.sc, 3, s0, 40.0, t0);
  for (int i = 0; i < kEstimatorTargets; ++i) EXPECT_FLOAT_EQ(data.frames.target[i], t0[i]);
  // Frames are stored once: a step's next frame is the following step's
  // current, and its previous one the current of the step the band's frame
  // gap back (the flight's first frame while fewer steps exist).
  const auto gap = static_cast<std::size_t>(w.sc.episode.frame_gap_steps[2]);
  const std::size_t flight = data.steps.size() / 2;
  for (std::size_t i = 0; i + 1 < flight; ++i) {
    EXPECT_EQ(data.steps[i].next, data.steps[i + 1].cur);
    const std::size_t back = i + 1 >= gap ? i + 1 - gap : 0;
    EXPECT_EQ(data.steps[i + 1].prev, data.steps[back].cur) << "step " << i + 1;
  }
}

TEST(Dagger, TheVisionAgentFliesWhenTheExpertShareIsZero) {
  World& w = world();
  nn::Actor<float> actor(arch_from_scenario(w.sc));
  nn::Rng init(4);
  actor.init(init);
  const sim::BaselineController expert(w.sc, w.env.dynamics());
  BandData data;
  data.frames = FrameSet(w.sc.camera.image_px, kEstimatorTargets);
  nn::Rng rng(6);
  const OnPolicyFlights out = fly_and_label(
      w.env, 1, actor, expert, 0.0, 1, [&](int) { w.env.reset(7); }, data, rng);
  ASSERT_GT(out.steps, 0);
  // An untrained agent's actions are not the baseline's.
  double diff = 0;
  for (const DemoStep& d : data.steps) {
    for (int a = 0; a < 3; ++a) diff += std::abs(d.action[a] - d.expert_action[a]);
  }
  EXPECT_GT(diff / out.steps, 0.05);
}

// The shipped iterate is the best of the sequence, ties to the one trained on
// more rounds, and a resume rebuilds the same choice from the report.
TEST(Dagger, BestIterateKeepsTheBestAndBreaksTiesTowardsMoreData) {
  BestIterate b;
  EXPECT_TRUE(b.offer(0, 120));
  EXPECT_TRUE(b.offer(1, 180));
  EXPECT_FALSE(b.offer(2, 179));
  EXPECT_TRUE(b.offer(3, 180));
  EXPECT_FALSE(b.offer(4, 90));
  EXPECT_EQ(b.after(), 3);
  EXPECT_EQ(b.goal_count(), 180);

  const nlohmann::json rounds = nlohmann::json::parse(R"([
    {"round": 1, "validation": {"goal_count": 120}},
    {"round": 2, "validation": {"goal_count": 180}},
    {"round": 3, "validation": {"goal_count": 179}},
    {"round": 4}
  ])");
  const BestIterate resumed = BestIterate::from_rounds(rounds);
  EXPECT_EQ(resumed.after(), 1);
  EXPECT_EQ(resumed.goal_count(), 180);
  EXPECT_EQ(BestIterate::from_rounds(nlohmann::json::array()).after(), -1);
}

}  // namespace
}  // namespace jezero::trainer
