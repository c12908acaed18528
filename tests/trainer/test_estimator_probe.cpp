// The estimator probe (trainer/estimator_probe.hpp): bins account for every
// held-out sample, the prior column is the held-out flights' own RMS
// distance from the target, the held-out random-state pairs are scored per
// bin too, and the reports carry the table.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "sim/landing_env.hpp"
#include "sim/terrain.hpp"
#include "tests/trainer/shipped_world.hpp"
#include "trainer/demonstrations.hpp"
#include "trainer/estimator_probe.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {
namespace {

using World = test::ShippedWorld;
World& world() { return test::shipped_world(); }

TEST(EstimatorProbe, BinsCoverTheHeldOutFlightsAndThePriorIsTheirDistance) {
  const sim::Scenario& sc = world().sc;
  sim::LandingEnv& env = world().env;
  ProbeOptions o;
  o.band = 3;
  o.train_flights = 3;
  o.held_out_flights = 2;
  o.epochs = 1;
  o.bins = 3;
  o.seed = 4;
  o.random_pairs = 50;
  o.held_out_pairs = 60;
  const ProbeReport r = probe_estimator(env, o);
  EXPECT_EQ(r.random_pairs, 50);
  EXPECT_EQ(r.training.pair_train_samples + r.training.pair_validation_samples, 50);
  int pairs = 0;
  for (const ProbeBin& b : r.bins) pairs += b.pair_samples;
  EXPECT_EQ(pairs, 60);
  ASSERT_EQ(r.bins.size(), 3U);
  int n = 0;
  for (const ProbeBin& b : r.bins) n += b.samples;
  EXPECT_EQ(n, r.held_out_samples);
  EXPECT_GT(n, 10);
  EXPECT_DOUBLE_EQ(r.bins.front().z_lo_m, 0.0);
  EXPECT_DOUBLE_EQ(r.bins.back().z_hi_m, sc.episode.agent3_below_m);

  // The same held-out flights, flown again: their RMS horizontal distance.
  const std::vector<BandData> held =
      collect_demonstrations(env, o.held_out_flights, sc.train.demo_action_noise, o.seed + 98);
  const FrameSet& h = held[2].frames;
  ASSERT_EQ(h.samples(), r.held_out_samples);
  const double s = band_scale(sc, 3).position_m;
  double d2 = 0.0;
  for (int i = 0; i < h.samples(); ++i) {
    const float* t = &h.target[static_cast<std::size_t>(i) * static_cast<std::size_t>(h.targets)];
    d2 += std::pow(t[0] * s, 2) + std::pow(t[1] * s, 2);
  }
  double d2_bins = 0.0;
  for (const ProbeBin& b : r.bins) d2_bins += b.distance_rms_m * b.distance_rms_m * b.samples;
  EXPECT_NEAR(d2_bins, d2, 1e-6 * std::max(1.0, d2));
  for (const ProbeBin& b : r.bins) {
    EXPECT_TRUE(std::isfinite(b.position_rmse_m));
    EXPECT_GE(b.velocity_rmse_mps, 0.0);
  }

  const nlohmann::json j = probe_json(r);
  EXPECT_EQ(j.at("band"), 3);
  EXPECT_EQ(j.at("held_out_seed"), o.seed + 98);
  EXPECT_EQ(j.at("bins").size(), 3U);
  EXPECT_EQ(j.at("random_pairs_trained"), 50);
  EXPECT_TRUE(j.at("bins")[0].at("random_pairs").contains("velocity_rmse_mps"));
  const std::string md = probe_markdown(r);
  EXPECT_NE(md.find("| 0-10 m |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 20-30 m |"), std::string::npos) << md;
}

TEST(EstimatorProbe, RejectsABandOutsideOneToThree) {
  ProbeOptions o;
  o.band = 4;
  EXPECT_THROW(probe_estimator(world().env, o), std::invalid_argument);
}

}  // namespace
}  // namespace jezero::trainer
