#include "trainer/state_encoding.hpp"

#include <algorithm>
#include <cmath>

#include "sim/camera.hpp"
#include "sim/reward.hpp"

namespace jezero::trainer {

BandScale band_scale(const sim::Scenario& s, int agent) {
  const auto i = static_cast<std::size_t>(agent - 1);
  return {s.train.position_scale_m.at(i), s.train.velocity_scale_mps.at(i)};
}

std::pair<double, double> band_altitude_range(const sim::Scenario& s, int band) {
  if (band == 1) return {s.episode.agent1_above_m, s.initial.z_m.hi};
  if (band == 2) return {s.episode.agent3_below_m, s.episode.agent1_above_m};
  return {0.0, s.episode.agent3_below_m};
}

AltitudeBins::AltitudeBins(const sim::Scenario& s, int band, int count_)
    : count(std::max(1, count_)) {
  const auto [lo, hi] = band_altitude_range(s, band);
  lo_ = lo;
  width_ = (hi - lo) / count;
}

std::size_t AltitudeBins::of(double z_m) const {
  return static_cast<std::size_t>(
      std::clamp(static_cast<int>(std::floor((z_m - lo_) / width_)), 0, count - 1));
}

namespace {

void encode_common(const sim::Scenario& s, int agent, const sim::LanderState& st, double v0,
                   float* out) {
  const BandScale k = band_scale(s, agent);
  const Eigen::Vector3d vs = sim::steady_target_velocity(s.reward, st.p_m, v0);
  for (int i = 0; i < 3; ++i) {
    out[i] = static_cast<float>(st.p_m[i] / k.position_m);
    out[3 + i] = static_cast<float>(st.v_mps[i] / k.velocity_mps);
    out[6 + i] = static_cast<float>(vs[i] / k.velocity_mps);
  }
}

}  // namespace

void encode_critic_state(const sim::Scenario& s, int agent, const sim::LanderState& st, double v0,
                         float* out) {
  encode_common(s, agent, st, v0, out);
  const double prop = s.lander.wet_mass_kg - s.lander.dry_mass_kg;
  out[9] = static_cast<float>((st.mass_kg - s.lander.dry_mass_kg) / prop);
  out[10] = static_cast<float>(v0 / band_scale(s, agent).velocity_mps);
}

double lateral_target_unit_m(const sim::Scenario& s, int agent, double altitude_m) {
  if (s.train.estimator_lateral_position.at(static_cast<std::size_t>(agent - 1)) ==
      sim::LateralTarget::kScaled)
    return band_scale(s, agent).position_m;
  return 0.5 * sim::footprint_m(s.camera, std::max(altitude_m, 1.0));
}

void encode_estimator_targets(const sim::Scenario& s, int agent, const sim::LanderState& st,
                              double v0, float* out) {
  encode_common(s, agent, st, v0, out);
  if (s.train.estimator_lateral_position.at(static_cast<std::size_t>(agent - 1)) ==
      sim::LateralTarget::kScaled)
    return;  // encode_common wrote p / s_p
  const double unit = lateral_target_unit_m(s, agent, st.p_m.z());
  const double lim = s.train.estimator_view_limit;
  for (int i = 0; i < 2; ++i) out[i] = static_cast<float>(std::clamp(st.p_m[i] / unit, -lim, lim));
}

}  // namespace jezero::trainer
