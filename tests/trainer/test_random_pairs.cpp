// Random-state estimator pairs (trainer/random_pairs.hpp): each sample's
// previous frame is the camera's view where a lander at the sample's
// velocity was the band's frame gap earlier, the states stay inside the
// ranges the header states, the velocity carries no trace of the position,
// and the estimator trains on them beside flights and reports them apart.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "sim/camera.hpp"
#include "sim/terrain.hpp"
#include "trainer/arch_from_scenario.hpp"
#include "trainer/estimator.hpp"
#include "trainer/random_pairs.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {
namespace {

struct World {
  sim::Scenario sc = sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  sim::Terrain terrain = sim::Terrain::from_scenario(sc);
};

World& world() {
  static World w;
  return w;
}

Eigen::Vector3d decode(const FrameSet& fs, int i, int first, double scale) {
  const float* t = &fs.target[static_cast<std::size_t>(i) * static_cast<std::size_t>(fs.targets)];
  return {t[first] * scale, t[first + 1] * scale, t[first + 2] * scale};
}

// Mean absolute difference of a stored frame from a rendered one (0-255).
double difference(const FrameSet& fs, std::int32_t id, const cv::Mat& m) {
  const std::uint8_t* a = fs.frame(id);
  const std::uint8_t* b = m.ptr<std::uint8_t>();
  double sum = 0;
  for (int i = 0; i < fs.frame_bytes; ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / fs.frame_bytes;
}

TEST(RandomPairs, PreviousFrameIsTheViewAGapBackAtConstantVelocity) {
  const World& w = world();
  for (int band = 1; band <= 3; ++band) {
    const FrameSet fs = random_state_pairs(w.sc, w.terrain, band, 6, 11);
    ASSERT_EQ(fs.samples(), 6);
    ASSERT_EQ(fs.frame_count(), 12);
    const BandScale s = band_scale(w.sc, band);
    const double back_s = w.sc.episode.frame_gap_steps[static_cast<std::size_t>(band - 1)] *
                          w.sc.lander.control_period_s;
    sim::Camera camera(w.sc.camera, w.terrain);
    cv::Mat view;
    for (int i = 0; i < fs.samples(); ++i) {
      // The targets hold p and v as floats: rendered again from them the
      // views agree to a fraction of a grey level.
      const Eigen::Vector3d p = decode(fs, i, 0, s.position_m);
      const Eigen::Vector3d v = decode(fs, i, 3, s.velocity_mps);
      camera.render(p, view);
      EXPECT_LT(difference(fs, fs.current[static_cast<std::size_t>(i)], view), 0.05) << band;
      camera.render(p - v * back_s, view);
      EXPECT_LT(difference(fs, fs.previous[static_cast<std::size_t>(i)], view), 0.05) << band;
    }
  }
}

TEST(RandomPairs, StatesStayInTheBandsRanges) {
  const World& w = world();
  // Band 2 as shipped; band 3 with its offsets held to 1.25 nadir half-views
  // and a descent bound apart from its velocity scale.
  sim::Scenario near = w.sc;
  near.train.random_pair_view_widths[2] = 1.25;
  near.train.random_pair_descent_mps[2] = 12.0;
  for (const auto& [sc, band] : {std::pair<const sim::Scenario*, int>{&w.sc, 2}, {&near, 3}}) {
    const auto k = static_cast<std::size_t>(band - 1);
    const FrameSet fs = random_state_pairs(*sc, w.terrain, band, 200, 3);
    const BandScale s = band_scale(*sc, band);
    const auto [z_lo, z_hi] = band_altitude_range(*sc, band);
    const double lateral = sc->train.random_pair_speed_mps[k];
    const double descent = sc->train.random_pair_descent_mps[k];
    const double widths = sc->train.random_pair_view_widths[k];
    double widest = 0;
    for (int i = 0; i < fs.samples(); ++i) {
      const Eigen::Vector3d p = decode(fs, i, 0, s.position_m);
      const Eigen::Vector3d v = decode(fs, i, 3, s.velocity_mps);
      const double offset =
          widths > 0 ? std::min(s.position_m, widths * 0.5 * sim::footprint_m(sc->camera, p.z()))
                     : s.position_m;
      EXPECT_LE(std::abs(p.x()), offset * (1 + 1e-5) + 1e-5) << band;
      EXPECT_LE(std::abs(p.y()), offset * (1 + 1e-5) + 1e-5) << band;
      widest = std::max(widest, std::max(std::abs(p.x()), std::abs(p.y())) / offset);
      EXPECT_GE(p.z(), z_lo - 1e-3) << band;
      EXPECT_LE(p.z(), z_hi + 1e-3) << band;
      EXPECT_LE(std::abs(v.x()), lateral * (1 + 1e-6)) << band;
      EXPECT_LE(std::abs(v.y()), lateral * (1 + 1e-6)) << band;
      EXPECT_LE(v.z(), 0.0) << band;
      EXPECT_GE(v.z(), -descent * (1 + 1e-6)) << band;
    }
    // The offsets fill their range rather than cluster at the target.
    EXPECT_GT(widest, 0.9) << band;
  }
}

// Along demonstrated descents v points at the target; here it must not.
TEST(RandomPairs, VelocityDoesNotFollowFromPosition) {
  const World& w = world();
  const FrameSet fs = random_state_pairs(w.sc, w.terrain, 3, 400, 8);
  double sxy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < fs.samples(); ++i) {
    const float* t = &fs.target[static_cast<std::size_t>(i) * static_cast<std::size_t>(fs.targets)];
    sxy += t[0] * t[3];
    sxx += t[0] * t[0];
    syy += t[3] * t[3];
  }
  EXPECT_LT(std::abs(sxy / std::sqrt(sxx * syy)), 0.15);
}

TEST(RandomPairs, ASeedGivesTheSameBytes) {
  const World& w = world();
  const FrameSet a = random_state_pairs(w.sc, w.terrain, 1, 5, 21);
  const FrameSet b = random_state_pairs(w.sc, w.terrain, 1, 5, 21);
  const FrameSet c = random_state_pairs(w.sc, w.terrain, 1, 5, 22);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.target, b.target);
  EXPECT_NE(a.target, c.target);
}

TEST(RandomPairs, EstimatorTrainsOnThemAndReportsThemApartFromFlights) {
  const World& w = world();
  nn::ArchSpec arch = arch_from_scenario(w.sc);
  arch.conv_channels = {1, 1, 1};
  arch.extractor_dense = {4, 4, 2};
  nn::Rng rng(5);
  nn::Extractor<float> extractor(arch);
  extractor.init(rng);
  nn::Dense<float> head(arch.features(), kEstimatorTargets);
  head.init(rng);
  // "Flights": two runs of pairs chained as flights store them.
  FrameSet flights = random_state_pairs(w.sc, w.terrain, 3, 1, 1);
  for (int i = 0; i < 30; ++i) flights.add_sample(1, 0, &flights.target[0]);
  const FrameSet pairs = random_state_pairs(w.sc, w.terrain, 3, 200, 2);
  sim::TrainParams p = w.sc.train;
  p.estimator_batch = 32;
  const EstimatorReport with =
      pretrain_estimator(extractor, head, flights, p, 1, rng, "test", &pairs);
  EXPECT_EQ(with.train_samples + with.validation_samples, flights.samples());
  EXPECT_EQ(with.pair_train_samples + with.pair_validation_samples, pairs.samples());
  // Each pair is its own segment: about the validation fraction is held out.
  EXPECT_NEAR(with.pair_validation_samples, p.estimator_validation_fraction * pairs.samples(), 15);
  EXPECT_GT(with.pair_validation_loss, 0.0);
  const EstimatorReport without = pretrain_estimator(extractor, head, flights, p, 1, rng, "test");
  EXPECT_EQ(without.pair_train_samples, 0);
  EXPECT_EQ(without.pair_validation_loss, 0.0);
}

}  // namespace
}  // namespace jezero::trainer
