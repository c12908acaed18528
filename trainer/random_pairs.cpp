#include "trainer/random_pairs.hpp"

#include <fmt/format.h>

#include <opencv2/core.hpp>

#include "common/progress.hpp"
#include "common/rng.hpp"
#include "sim/camera.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {

FrameSet random_state_pairs(const sim::Scenario& s, const sim::Terrain& terrain, int band, int n,
                            std::uint64_t seed) {
  const auto k = static_cast<std::size_t>(band - 1);
  const int px = s.camera.image_px;
  FrameSet out(px, kEstimatorTargets);
  if (n <= 0) return out;
  sim::Camera camera(s.camera, terrain);
  Rng rng(seed);
  const auto [z_lo, z_hi] = band_altitude_range(s, band);
  const BandScale scale = band_scale(s, band);
  const double lateral = s.train.random_pair_speed_mps.at(k);
  const double descent = s.train.random_pair_descent_mps.at(k);
  const double view_widths = s.train.random_pair_view_widths.at(k);
  const double back_s = s.episode.frame_gap_steps.at(k) * s.lander.control_period_s;
  // Not below a metre: the nadir view of a lander on the ground is its own pad.
  const double z_min = std::max(z_lo, 1.0);
  cv::Mat now(px, px, CV_8UC3), before(px, px, CV_8UC3);
  out.frames.reserve(static_cast<std::size_t>(n) * 2 * static_cast<std::size_t>(out.frame_bytes));
  float target[kEstimatorTargets];
  Progress progress(fmt::format("band {} random-state pairs", band), n, "pairs");
  for (int i = 0; i < n;) {
    sim::LanderState st;
    st.p_m = {rng.uniform(-scale.position_m, scale.position_m),
              rng.uniform(-scale.position_m, scale.position_m), rng.uniform(z_min, z_hi)};
    if (view_widths > 0) {
      // The same draws, shrunk towards the target: agent 3 flies within a
      // few metres of it, where a +-30 m offset would mostly not see it.
      const double half = view_widths * 0.5 * camera.footprint_m(st.p_m.z());
      st.p_m.head<2>() *= std::min(1.0, half / scale.position_m);
    }
    st.v_mps = {rng.uniform(-lateral, lateral), rng.uniform(-lateral, lateral),
                rng.uniform(-descent, 0.0)};
    st.mass_kg = s.lander.wet_mass_kg;
    const Eigen::Vector3d v_init(rng.uniform(s.initial.vx_mps.lo, s.initial.vx_mps.hi),
                                 rng.uniform(s.initial.vy_mps.lo, s.initial.vy_mps.hi),
                                 rng.uniform(s.initial.vz_mps.lo, s.initial.vz_mps.hi));
    const Eigen::Vector3d past = st.p_m - st.v_mps * back_s;
    if (camera.render(st.p_m, now) >= s.camera.lost_black_fraction) continue;
    if (camera.render(past, before) >= s.camera.lost_black_fraction) continue;
    encode_estimator_targets(s, band, st, v_init.norm(), target);
    const std::int32_t prev = out.add_frame(before.ptr<std::uint8_t>());
    const std::int32_t cur = out.add_frame(now.ptr<std::uint8_t>());
    out.add_sample(cur, prev, target);
    ++i;
    if (i % 1024 == 0 || i == n) progress.update(i);
  }
  progress.finish(fmt::format("{} samples", n));
  return out;
}

}  // namespace jezero::trainer
