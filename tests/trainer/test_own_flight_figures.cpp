// Own-flight figures (trainer/own_flight_figures.hpp): an estimate off by
// known amounts on each axis gives those amounts back, laterally and
// vertically, as RMSE and bias in the altitude bin of the state, and the
// action error splits into its lateral and vertical parts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sim/camera.hpp"
#include "tests/sim/scenario_fixture.hpp"
#include "trainer/own_flight_figures.hpp"

namespace jezero::trainer {
namespace {

const sim::Scenario& shipped() {
  static const sim::Scenario s = sim::testing::shipped_scenario();
  return s;
}

// The estimate of `st` with position and velocity off by the given metres
// and metres per second.
std::vector<float> estimate_off(const sim::Scenario& s, int band, const sim::LanderState& st,
                                const Eigen::Vector3d& dp, const Eigen::Vector3d& dv) {
  sim::LanderState off = st;
  off.p_m += dp;
  off.v_mps += dv;
  std::vector<float> e(kEstimatorTargets);
  encode_estimator_targets(s, band, off, 40.0, e.data());
  return e;
}

TEST(OwnFlightFigures, EstimateErrorsComeBackPerAxisAndBin) {
  const sim::Scenario& s = shipped();
  const int band = 3;
  OwnFlightFigures f(s, band, 2);
  sim::LanderState st;
  st.mass_kg = s.lander.wet_mass_kg;
  st.v_mps = {0.5, -0.3, -2.0};
  // Two steps in the lower bin, alternating the lateral sign, the same
  // vertical bias; one step in the upper bin with no error.
  const Eigen::Vector3d label(0.2, -0.1, 0.3);
  for (int i = 0; i < 2; ++i) {
    st.p_m = {1.0, 2.0, 4.0 + i};
    const double sgn = i == 0 ? 1.0 : -1.0;
    const auto e = estimate_off(s, band, st, {sgn * 3.0, sgn * 4.0, 1.5}, {sgn * 0.6, 0.8, -0.7});
    f.add(st, 40.0, e.data(), label + Eigen::Vector3d(0.3, 0.4, -0.5), label);
  }
  st.p_m = {0.0, 0.0, 25.0};
  const auto exact = estimate_off(s, band, st, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  f.add(st, 40.0, exact.data(), label, label);

  const nlohmann::json j = f.json({});
  ASSERT_EQ(j.at("bins").size(), 2u);
  const auto& low = j.at("bins")[0];
  EXPECT_EQ(low.at("samples"), 2);
  // Lateral figures are the RMS length of the horizontal error vector.
  EXPECT_NEAR(low.at("lateral_position_rmse_m").get<double>(), 5.0, 1e-4);
  EXPECT_NEAR(low.at("lateral_velocity_rmse_mps").get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(low.at("altitude_rmse_m").get<double>(), 1.5, 1e-4);
  EXPECT_NEAR(low.at("altitude_bias_m").get<double>(), 1.5, 1e-4);
  EXPECT_NEAR(low.at("vertical_velocity_rmse_mps").get<double>(), 0.7, 1e-4);
  EXPECT_NEAR(low.at("vertical_velocity_bias_mps").get<double>(), -0.7, 1e-4);
  EXPECT_NEAR(low.at("lateral_action_error_rms").get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(low.at("vertical_action_error_rms").get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(low.at("vertical_label_rms").get<double>(), 0.3, 1e-9);
  const auto& high = j.at("bins")[1];
  EXPECT_EQ(high.at("samples"), 1);
  EXPECT_NEAR(high.at("altitude_rmse_m").get<double>(), 0.0, 1e-4);
  EXPECT_NEAR(high.at("vertical_velocity_bias_mps").get<double>(), 0.0, 1e-4);
  EXPECT_NEAR(high.at("lateral_action_error_rms").get<double>(), 0.0, 1e-12);
  EXPECT_FALSE(j.contains("handover_median_distance_m"));
}

// In "view" units the lateral target is the target's offset in half-widths
// of the nadir view: the view's edge is 1 at every altitude, and the figures
// still come back in metres.
TEST(OwnFlightFigures, ViewUnitsPutTheViewEdgeAtOneAndReportMetres) {
  sim::Scenario s = shipped();
  const int band = 2;
  s.train.estimator_lateral_position[band - 1] = sim::LateralTarget::kView;
  sim::LanderState st;
  st.mass_kg = s.lander.wet_mass_kg;
  for (double z : {40.0, 350.0}) {
    const double half = 0.5 * sim::footprint_m(s.camera, z);
    EXPECT_DOUBLE_EQ(lateral_target_unit_m(s, band, z), half);
    st.p_m = {half, -0.5 * half, z};
    float t[kEstimatorTargets];
    encode_estimator_targets(s, band, st, 40.0, t);
    EXPECT_FLOAT_EQ(t[0], 1.0f) << z;
    EXPECT_FLOAT_EQ(t[1], -0.5f) << z;
    EXPECT_FLOAT_EQ(t[2], static_cast<float>(z / band_scale(s, band).position_m)) << z;
    EXPECT_TRUE(sim::sees_target(s.camera, st.p_m));
    // Beyond the limit the target holds only the direction.
    st.p_m = {-10.0 * half, 3.0 * half, z};
    encode_estimator_targets(s, band, st, 40.0, t);
    EXPECT_FLOAT_EQ(t[0], static_cast<float>(-s.train.estimator_view_limit)) << z;
    EXPECT_FLOAT_EQ(t[1], static_cast<float>(s.train.estimator_view_limit)) << z;
  }
  // The same 3-4-5 m error at 40 m and at 350 m: 5 m RMS in both bins.
  OwnFlightFigures f(s, band, 2);
  for (double z : {40.0, 350.0}) {
    st.p_m = {10.0, -20.0, z};
    const auto e = estimate_off(s, band, st, {3.0, 4.0, 0.0}, Eigen::Vector3d::Zero());
    f.add(st, 40.0, e.data(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  const nlohmann::json j = f.json({});
  for (const auto& bin : j.at("bins"))
    EXPECT_NEAR(bin.at("lateral_position_rmse_m").get<double>(), 5.0, 1e-3);
  // A lander far out of view, estimated at the limit: the figure is its true
  // distance from the limit, not the clipped targets' zero difference.
  OwnFlightFigures far(s, band, 1);
  st.p_m = {400.0, 0.0, 40.0};
  const auto at_limit = estimate_off(s, band, st, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  far.add(st, 40.0, at_limit.data(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double limit_m = s.train.estimator_view_limit * 0.5 * sim::footprint_m(s.camera, 40.0);
  EXPECT_NEAR(far.json({}).at("bins")[0].at("lateral_position_rmse_m").get<double>(),
              400.0 - limit_m, 1e-3);
}

}  // namespace
}  // namespace jezero::trainer
