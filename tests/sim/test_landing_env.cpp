#include "sim/landing_env.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <vector>

#include "scenario_fixture.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/camera.hpp"
#include "sim/flight.hpp"

namespace jezero::sim {
namespace {
using namespace jezero::sim::testing;
using V = Eigen::Vector3d;

// A flat 6 km x 6 km field at height 0 in 50 m cells, no sub-grid detail;
// `colour` paints each cell's RGB.
template <class Colour>
std::shared_ptr<const Terrain> flat_field(Colour colour) {
  TerrainGrid g;
  g.spacing_m = 50.0;
  g.nx = g.ny = 121;
  g.x0_m = g.y0_m = -3000.0;
  g.height_m.assign(static_cast<std::size_t>(g.nx * g.ny), 0.0F);
  g.rgba.assign(static_cast<std::size_t>(4 * g.nx * g.ny), 255);
  for (std::size_t i = 0; i < g.rgba.size(); i += 4) colour(&g.rgba[i]);
  return std::make_shared<const Terrain>(Terrain::from_grid(std::move(g), SurfaceDetail{}));
}

// Plain: every frame alike.
std::shared_ptr<const Terrain> flat_field() {
  return flat_field([](std::uint8_t* c) { c[0] = 190, c[1] = 110, c[2] = 70; });
}

class LandingEnvTest : public ::testing::Test {
 protected:
  LandingEnvTest() : scenario_(shipped_scenario()), env_(scenario_, flat_field()) {}
  LanderState at(V p, V v, double mass = 1905.0) {
    LanderState s;
    s.p_m = p;
    s.v_mps = v;
    s.mass_kg = mass;
    return s;
  }
  Scenario scenario_;
  LandingEnv env_;
};

TEST_F(LandingEnvTest, SoftTouchdownAtTargetLands) {
  env_.reset_to(at({1, 1, 0.3}, {0, 0, -1}), 40.0);
  // No thrust: v_z = -1 - g dt = -1.742, z = 0.3 - 0.348 < 0.
  const StepResult& r = env_.step_thrust(V::Zero());
  EXPECT_EQ(r.outcome, Outcome::kLanded);
  EXPECT_EQ(r.reward.success, 40.0);
  EXPECT_TRUE(env_.done());
  EXPECT_EQ(r.agent, 3);
}

TEST_F(LandingEnvTest, FastTouchdownCrashes) {
  env_.reset_to(at({1, 1, 0.5}, {0, 0, -5}), 40.0);
  const StepResult& r = env_.step_thrust(V::Zero());
  EXPECT_EQ(r.outcome, Outcome::kCrashed);
  EXPECT_EQ(r.reward.success, 0.0);
}

TEST_F(LandingEnvTest, TouchdownOffTargetCrashes) {
  env_.reset_to(at({20, 0, 0.2}, {0, 0, -1}), 40.0);
  EXPECT_EQ(env_.step_thrust(V::Zero()).outcome, Outcome::kCrashed);
}

TEST_F(LandingEnvTest, CameraPastTheEdgeIsLost) {
  // Half the footprint beyond the +x edge of the field.
  env_.reset_to(at({3000, 0, 1200}, {0, 0, -20}), 40.0);
  const StepResult& r = env_.step_thrust(V(0, 0, 7000));
  EXPECT_EQ(r.outcome, Outcome::kLost);
  EXPECT_EQ(r.reward.lost, -100.0);
  EXPECT_NEAR(r.black_fraction, 0.5, 0.06);
}

TEST_F(LandingEnvTest, InsideTheFieldIsNotLost) {
  env_.reset_to(at({0, 0, 1200}, {0, 0, -20}), 40.0);
  const StepResult& r = env_.step_thrust(V(0, 0, 7000));
  EXPECT_EQ(r.outcome, Outcome::kRunning);
  EXPECT_EQ(r.black_fraction, 0.0);
  EXPECT_EQ(r.reward.lost, 0.0);
}

TEST_F(LandingEnvTest, PropellantExhaustedFallsWithoutFuel) {
  env_.reset_to(at({0, 0, 100}, {0, 0, -5}, 1505.0 + 0.05), 40.0);
  const StepResult& r = env_.step_thrust(V(0, 0, 13258));
  EXPECT_EQ(r.outcome, Outcome::kOutOfFuel);
  EXPECT_NEAR(r.forces.fuel_used_kg, 0.05, 1e-12);
  EXPECT_LE(env_.state().p_m.z(), 0.0);  // the fall was flown out to the ground
  EXPECT_LT(env_.state().v_mps.z(), -20.0);
}

TEST_F(LandingEnvTest, TimeLimitTruncates) {
  Scenario s = scenario_;
  s.episode.max_time_s = 1.0;
  LandingEnv env(s, flat_field());
  env.reset_to(at({0, 0, 500}, {0, 0, 0}), 40.0);
  int steps = 0;
  while (!env.done()) {
    env.step_thrust(V(0, 0, env.state().mass_kg * s.lander.gravity_mps2));
    ++steps;
  }
  EXPECT_EQ(env.last().outcome, Outcome::kTimeLimit);
  EXPECT_EQ(steps, 5);
}

TEST_F(LandingEnvTest, ObservationIsCurrentAndPreviousFrame) {
  const Observation& o0 = env_.reset_to(at({100, 0, 800}, {10, 0, -30}), 40.0);
  EXPECT_EQ(o0.current.rows, 24);
  EXPECT_EQ(o0.current.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(o0.current, o0.previous, cv::NORM_INF), 0.0);  // I_(t-1) = I_t at reset
  const cv::Mat first = o0.current.clone();
  env_.step_thrust(V::Zero());
  EXPECT_EQ(cv::norm(env_.observation().previous, first, cv::NORM_INF), 0.0);
}

// A random colour per cell: frames change as the lander moves.
std::shared_ptr<const Terrain> textured_field() {
  std::uint32_t h = 12345;
  return flat_field([&h](std::uint8_t* c) {
    for (int k = 0; k < 3; ++k) {
      h = h * 1664525U + 1013904223U;
      c[k] = static_cast<std::uint8_t>(h >> 24);
    }
  });
}

TEST_F(LandingEnvTest, PreviousFrameIsTheFlyingAgentsGapBack) {
  Scenario sc = scenario_;
  sc.episode.frame_gap_steps = {4, 1, 1};
  LandingEnv env(sc, textured_field());
  // Agent 1 for three steps, then agent 2 below 400 m.
  std::vector<cv::Mat> frames{env.reset_to(at({0, 0, 430}, {25, 0, -40}), 50.0).current.clone()};
  EXPECT_EQ(env.previous_steps_back(), 0);
  int agent1_steps = 0, agent2_steps = 0;
  for (int t = 1; t <= 10; ++t) {
    env.step_thrust(V::Zero());
    frames.push_back(env.observation().current.clone());
    ASSERT_GT(cv::norm(frames[t], frames[t - 1], cv::NORM_INF), 0.0) << "frames must differ";
    const int back = env.agent() == 1 ? std::min(4, t) : 1;
    (env.agent() == 1 ? agent1_steps : agent2_steps) += 1;
    EXPECT_EQ(env.previous_steps_back(), back) << t;
    EXPECT_EQ(cv::norm(env.observation().previous, frames[t - back], cv::NORM_INF), 0.0) << t;
    EXPECT_EQ(cv::norm(env.recent_frame(back), frames[t - back], cv::NORM_INF), 0.0) << t;
  }
  EXPECT_GE(agent1_steps, 2);
  EXPECT_GE(agent2_steps, 2);
  EXPECT_THROW(env.recent_frame(5), std::out_of_range);  // the ring holds 4 + 1
  // A new descent forgets the old frames.
  env.reset_to(at({0, 0, 800}, {25, 0, -40}), 50.0);
  EXPECT_EQ(env.previous_steps_back(), 0);
  EXPECT_THROW(env.recent_frame(1), std::out_of_range);
}

TEST_F(LandingEnvTest, ResetIsDeterministicPerSeed) {
  env_.reset(42);
  const LanderState a = env_.state();
  env_.reset(43);
  env_.reset(42);
  EXPECT_EQ(env_.state().p_m, a.p_m);
  EXPECT_EQ(env_.state().v_mps, a.v_mps);
  EXPECT_EQ(env_.v0_mps(), a.v_mps.norm());
  const InitialState& r = scenario_.initial;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const LanderState s = sample_initial_state(scenario_, seed);
    EXPECT_GE(s.p_m.x(), r.x_m.lo);
    EXPECT_LT(s.p_m.x(), r.x_m.hi);
    EXPECT_GE(s.p_m.z(), r.z_m.lo);
    EXPECT_LT(s.p_m.z(), r.z_m.hi);
    EXPECT_GE(s.v_mps.z(), r.vz_mps.lo);
    EXPECT_LT(s.v_mps.z(), r.vz_mps.hi);
    EXPECT_EQ(s.mass_kg, 1905.0);
  }
}

TEST_F(LandingEnvTest, AgentBands) {
  EXPECT_EQ(agent_for_altitude(scenario_.episode, 1200), 1);
  EXPECT_EQ(agent_for_altitude(scenario_.episode, 400.5), 1);
  EXPECT_EQ(agent_for_altitude(scenario_.episode, 400), 2);
  EXPECT_EQ(agent_for_altitude(scenario_.episode, 30), 2);
  EXPECT_EQ(agent_for_altitude(scenario_.episode, 29.9), 3);
}

TEST(Baseline, LandsOnTheShippedScenario) {
  const Scenario s = shipped_scenario();
  auto terrain = std::make_shared<const Terrain>(Terrain::from_scenario(s));
  LandingEnv env(s, terrain);
  const BaselineController c(s, env.dynamics());
  const Policy policy = [&](const LandingEnv& e) { return c.action(e.state(), e.v0_mps()); };
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const FlightRecord r = fly_episode(env, seed, policy);
    EXPECT_EQ(r.outcome, Outcome::kLanded) << "seed " << seed;
    EXPECT_LT(r.touchdown_error_m(), 5.0);
    EXPECT_LT(r.touchdown_speed_mps(), 2.0);
    EXPECT_GT(r.fuel_used_kg(), 100.0);
    EXPECT_LT(r.fuel_used_kg(), 400.0);
  }
}

// With lateral_gain k the baseline closes its lateral offset d like
// height^k; the nadir view (half width 0.514 h) then holds the target for
// the rest of the descent, which Eq. 16's straight line (k = 1) does not.
TEST(Baseline, LateralGainKeepsTheTargetInTheNadirView) {
  // The share of agent 2's band (400-30 m) flown with the target inside the
  // nadir view (half width 0.514 h), from 1900 m off at 1200 m. Eq. 16's
  // straight line keeps d / h near 1.6 all the way down.
  const auto share_in_view = [](double gain) {
    Scenario s = shipped_scenario();
    s.baseline.lateral_gain = gain;
    auto terrain = std::make_shared<const Terrain>(Terrain::from_scenario(s));
    LandingEnv env(s, terrain);
    const BaselineController c(s, env.dynamics());
    LanderState start;
    start.p_m = {-1400.0, 1300.0, 1200.0};
    start.v_mps = {10.0, -5.0, -40.0};
    start.mass_kg = s.lander.wet_mass_kg;
    env.reset_to(start, start.v_mps.norm());
    int steps = 0, in_view = 0;
    while (!env.done()) {
      const LanderState& st = env.state();
      if (st.p_m.z() < 400.0 && st.p_m.z() > 30.0) {
        ++steps;
        in_view += std::hypot(st.p_m.x(), st.p_m.y()) < 0.514 * st.p_m.z() ? 1 : 0;
      }
      env.step(c.action(st, env.v0_mps()));
    }
    EXPECT_EQ(env.last().outcome, Outcome::kLanded) << "gain " << gain;
    EXPECT_GT(steps, 20) << "gain " << gain;
    return static_cast<double>(in_view) / std::max(steps, 1);
  };
  EXPECT_LT(share_in_view(1.0), 0.1);
  EXPECT_EQ(share_in_view(3.0), 1.0);
}

// The labelling baseline picks its velocity-loop time constant by the band
// of the state: with the flying baseline's 0.5 s in a band it gives the same
// command, with a slower loop a proportionally smaller correction.
TEST(Baseline, LabelTimeConstantIsChosenByBand) {
  Scenario s = shipped_scenario();
  s.train.label_time_constant_s = {2.0, 0.5, 4.0};
  auto terrain = std::make_shared<const Terrain>(Terrain::from_scenario(s));
  LandingEnv env(s, terrain);
  const BaselineController flying(s, env.dynamics());
  const auto labeller = BaselineController::labeller(s, env.dynamics());
  LanderState st;
  st.mass_kg = 1800.0;
  st.v_mps = {0.2, -0.1, -3.0};
  st.p_m = {20.0, -10.0, 200.0};  // band 2: the same constant as the flying baseline
  EXPECT_EQ(labeller.thrust(st, 40.0), flying.thrust(st, 40.0));
  st.p_m = {2.0, -1.0, 900.0};  // band 1: 2 s, so a quarter of the lateral correction
  const Eigen::Vector3d f = flying.thrust(st, 40.0), l = labeller.thrust(st, 40.0);
  ASSERT_LT(std::abs(f.x()), s.lander.thrust_xy_max_n);  // not saturated: the ratio is exact
  ASSERT_LT(std::abs(f.y()), s.lander.thrust_xy_max_n);
  // thrust + drag = m (v* - v) / tau on the lateral axes
  const Eigen::Vector3d d = env.dynamics().drag(st.v_mps, st.p_m.z(), nullptr);
  EXPECT_NEAR((l.x() + d.x()) / (f.x() + d.x()), 0.25, 1e-9);
  EXPECT_NEAR((l.y() + d.y()) / (f.y() + d.y()), 0.25, 1e-9);
}

// The labeller's touchdown speed replaces the reward field's floor below the
// switch altitude: flown on the true state it lands that much slower (plus
// its velocity loop's lag), from the same start, and at the reward's own
// value it is the reward's field.
TEST(Baseline, LabellerTouchesDownAtItsOwnSpeed) {
  const auto touchdown = [](double label_speed) {
    Scenario s = shipped_scenario();
    s.train.label_time_constant_s = {0.5, 0.5, 0.5};
    s.train.label_touchdown_speed_mps = label_speed;
    auto terrain = std::make_shared<const Terrain>(Terrain::from_scenario(s));
    LandingEnv env(s, terrain);
    const auto labeller = BaselineController::labeller(s, env.dynamics());
    const FlightRecord r = fly_episode(
        env, 21, [&](const LandingEnv& e) { return labeller.action(e.state(), e.v0_mps()); });
    EXPECT_EQ(r.outcome, Outcome::kLanded) << "touchdown speed " << label_speed;
    return r;
  };
  const Scenario s = shipped_scenario();
  auto terrain = std::make_shared<const Terrain>(Terrain::from_scenario(s));
  LandingEnv env(s, terrain);
  const BaselineController flying(s, env.dynamics());
  const FlightRecord reward_field = fly_episode(
      env, 21, [&](const LandingEnv& e) { return flying.action(e.state(), e.v0_mps()); });
  const FlightRecord same = touchdown(-s.reward.v_offset_low_mps);
  EXPECT_EQ(same.touchdown_speed_mps(), reward_field.touchdown_speed_mps());
  EXPECT_EQ(same.fuel_used_kg(), reward_field.fuel_used_kg());
  const FlightRecord slow = touchdown(0.5);
  EXPECT_GT(reward_field.touchdown_speed_mps(), 1.0);
  EXPECT_LT(slow.touchdown_speed_mps(), reward_field.touchdown_speed_mps() - 0.4);
  EXPECT_GT(slow.touchdown_speed_mps(), 0.5);
  // Slower over the last metres costs hover propellant.
  EXPECT_GT(slow.fuel_used_kg(), reward_field.fuel_used_kg());
}

TEST(Camera, SeesTargetInsideHalfTheFootprint) {
  const CameraParams& c = shipped_scenario().camera;  // half width 18 / 35 of the height
  EXPECT_TRUE(sees_target(c, {0.0, 0.0, 100.0}));
  EXPECT_TRUE(sees_target(c, {51.0, -51.0, 100.0}));
  EXPECT_FALSE(sees_target(c, {52.0, 0.0, 100.0}));
  EXPECT_FALSE(sees_target(c, {0.0, -52.0, 100.0}));
  EXPECT_FALSE(sees_target(c, {0.0, 0.0, -1.0}));
}

}  // namespace
}  // namespace jezero::sim
