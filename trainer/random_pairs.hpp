#pragma once
// Estimator samples at random states, velocity drawn independently of
// position. Along demonstrated descents the velocity points at the target,
// so an extractor trained on them alone learns velocity partly from where the
// lander is; on its own flights the vision agent moves otherwise and the
// estimate fails (measured on run v6's agent 1: lateral velocity RMSE
// 9-14 m/s on its own flights against 2-7 m/s along the labeller's,
// docs/training.md). Pairs whose previous frame is rendered where a lander at
// constant velocity was `gap` periods earlier make the motion between the two
// frames the only cue to the velocity.
#include <cstdint>

#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/frame_set.hpp"

namespace jezero::trainer {

// `n` samples of band k (estimator targets as encode_estimator_targets): the
// position uniform over the band's altitudes and |x|, |y| <= the band's
// position scale; lateral velocity components uniform within
// [train] random_pair_speed_mps, vertical in [-velocity scale, 0]; v0 as the
// initial ranges draw it. Views that lose the camera are drawn again.
// Deterministic for a seed.
FrameSet random_state_pairs(const sim::Scenario& s, const sim::Terrain& terrain, int band, int n,
                            std::uint64_t seed);

}  // namespace jezero::trainer
