// The recovery executive's navigation filter: with the state known once, the
// lander's model carries it forward exactly; with noisy estimates the gain
// blends; the altimeter keeps the altitude.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/navigation_filter.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {
namespace {

constexpr int kFeatures = 16;

// A head that reads the scaled state from features 0-5 (what a perfect
// estimator would give).
NavigationModel perfect_model(double vision_gain, double altimeter_gain) {
  NavigationModel m;
  for (int a = 0; a < 3; ++a) {
    NavigationHead h;
    h.w = Eigen::MatrixXd::Zero(6, kFeatures + 1);
    for (int i = 0; i < 6; ++i) h.w(i, i) = 1.0;
    m.heads.push_back(h);
  }
  m.gains = {vision_gain, altimeter_gain};
  return m;
}

std::vector<float> features_of(const sim::Scenario& sc, const sim::LanderState& s, int agent,
                               const Eigen::Vector3d& velocity_offset = Eigen::Vector3d::Zero()) {
  const BandScale k = band_scale(sc, agent);
  std::vector<float> f(kFeatures, 0.0f);
  for (int i = 0; i < 3; ++i) {
    f[static_cast<std::size_t>(i)] = static_cast<float>(s.p_m[i] / k.position_m);
    f[static_cast<std::size_t>(3 + i)] =
        static_cast<float>((s.v_mps[i] + velocity_offset[i]) / k.velocity_mps);
  }
  return f;
}

struct Fixture {
  sim::Scenario sc = sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  std::shared_ptr<const sim::Terrain> terrain =
      std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv env{sc, terrain};
};

TEST(NavigationFilter, DeadReckonsTheLanderWithItsModel) {
  Fixture fx;
  fx.env.reset(11);
  const NavigationModel m = perfect_model(1.0, 0.0);
  NavigationFilter nav(fx.sc, fx.env.dynamics(), m);
  nav.start(fx.env.state().mass_kg);
  EXPECT_FALSE(nav.ready());
  const sim::LanderState s0 = fx.env.state();
  nav.correct(fx.env.agent(), features_of(fx.sc, s0, fx.env.agent()).data(), s0.p_m.z());
  ASSERT_TRUE(nav.ready());
  // Forty control periods (8 s) of a varying command with no camera at all.
  for (int k = 0; k < 40 && !fx.env.done(); ++k) {
    const Eigen::Vector3d a(0.3 * std::sin(0.2 * k), -0.2, 0.1 * k / 40.0);
    fx.env.step(a);
    nav.predict(fx.env.dynamics().thrust_from_action(a));
  }
  ASSERT_FALSE(fx.env.done());
  // The float features' rounding is the only error at the start.
  const BandScale k = band_scale(fx.sc, 1);
  const double tol_v = 1e-6 * k.velocity_mps;
  EXPECT_LT((nav.estimate().v_mps - fx.env.state().v_mps).norm(), 10 * tol_v);
  EXPECT_LT((nav.estimate().p_m - fx.env.state().p_m).norm(),
            1e-6 * k.position_m + 8.0 * 10 * tol_v);
  EXPECT_NEAR(nav.estimate().mass_kg, fx.env.state().mass_kg, 1e-9);
}

TEST(NavigationFilter, BlendsTheCameraAtItsGainAndTakesTheAltimeter) {
  Fixture fx;
  fx.env.reset(12);
  const NavigationModel m = perfect_model(0.25, 0.0);
  NavigationFilter nav(fx.sc, fx.env.dynamics(), m);
  nav.start(fx.env.state().mass_kg);
  const sim::LanderState s = fx.env.state();
  const int agent = fx.env.agent();
  nav.correct(agent, features_of(fx.sc, s, agent).data(), s.p_m.z());
  // A camera estimate 4 m/s off in x: a quarter of it is taken.
  const Eigen::Vector3d off(4.0, 0.0, 0.0);
  nav.correct(agent, features_of(fx.sc, s, agent, off).data(), s.p_m.z() - 3.0);
  EXPECT_NEAR(nav.estimate().v_mps.x(), s.v_mps.x() + 1.0, 1e-4);
  EXPECT_NEAR(nav.estimate().v_mps.y(), s.v_mps.y(), 1e-4);
  EXPECT_DOUBLE_EQ(nav.estimate().p_m.z(), s.p_m.z() - 3.0);  // the altimeter, not the camera
  // Distrusted: only the altimeter moves the estimate.
  const sim::LanderState before = nav.estimate();
  nav.correct_altitude(s.p_m.z() - 5.0);
  EXPECT_EQ(nav.estimate().v_mps, before.v_mps);
  EXPECT_EQ(nav.estimate().p_m.head<2>(), before.p_m.head<2>());
  EXPECT_DOUBLE_EQ(nav.estimate().p_m.z(), s.p_m.z() - 5.0);
}

TEST(NavigationFilter, AltimeterResidualCorrectsTheVerticalSpeed) {
  Fixture fx;
  fx.env.reset(13);
  const NavigationModel m = perfect_model(1.0, 0.5);
  NavigationFilter nav(fx.sc, fx.env.dynamics(), m);
  nav.start(fx.env.state().mass_kg);
  const sim::LanderState s = fx.env.state();
  nav.correct(fx.env.agent(), features_of(fx.sc, s, fx.env.agent()).data(), s.p_m.z());
  nav.predict(Eigen::Vector3d::Zero());
  const double predicted_z = nav.estimate().p_m.z();
  const double vz = nav.estimate().v_mps.z();
  const double dt = fx.sc.lander.control_period_s;
  nav.correct_altitude(predicted_z - 0.2);  // the lander is 0.2 m lower than predicted
  EXPECT_NEAR(nav.estimate().v_mps.z(), vz - 0.5 * 0.2 / dt, 1e-9);
  // A second altimeter reading without a prediction between adds nothing.
  nav.correct_altitude(predicted_z - 0.4);
  EXPECT_NEAR(nav.estimate().v_mps.z(), vz - 0.5 * 0.2 / dt, 1e-9);
}

}  // namespace
}  // namespace jezero::trainer
