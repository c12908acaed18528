#pragma once
// The true-state vectors the trainer uses beside the frames: the asymmetric
// critic's input (Pinto et al. 2017: the critic sees the simulator state, the
// flying actor only the frames) and the state estimator's regression targets.
// Both are scaled per agent band so that every entry is of order one.
#include <array>
#include <cstddef>
#include <utility>

#include "sim/dynamics.hpp"
#include "sim/scenario.hpp"

namespace jezero::trainer {

// p / s_p (3), v / s_v (3), v* / s_v (3, the field's self-consistent velocity),
// propellant fraction, v0 / s_v.
constexpr int kCriticStateDim = 11;
// p / s_p (3; or p_xy in nadir half-views, clipped to estimator_view_limit:
// [train] estimator_lateral_position),
// v / s_v (3), v* / s_v (3).
constexpr int kEstimatorTargets = 9;

struct BandScale {
  double position_m;    // s_p
  double velocity_mps;  // s_v
};

BandScale band_scale(const sim::Scenario& s, int agent);

// The altitude range of band k: agent 1 up to the highest initial altitude.
std::pair<double, double> band_altitude_range(const sim::Scenario& s, int band);

// `count` equal altitude bins across band k's range; altitudes outside it
// fall in the end bins (the reports' per-altitude tables).
struct AltitudeBins {
  AltitudeBins(const sim::Scenario& s, int band, int count);
  std::size_t of(double z_m) const;
  double lo_m(std::size_t b) const { return lo_ + width_ * static_cast<double>(b); }
  double hi_m(std::size_t b) const { return lo_m(b + 1); }
  int count;

 private:
  double lo_, width_;
};

// Metres per unit of agent k's lateral position target at altitude z: s_p, or
// the half-width of the nadir view at z (at least at 1 m, so the unit stays
// finite on the ground).
double lateral_target_unit_m(const sim::Scenario& s, int agent, double altitude_m);

void encode_critic_state(const sim::Scenario& s, int agent, const sim::LanderState& st,
                         double v0_mps, float* out);
void encode_estimator_targets(const sim::Scenario& s, int agent, const sim::LanderState& st,
                              double v0_mps, float* out);

}  // namespace jezero::trainer
