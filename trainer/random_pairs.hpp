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
// altitude uniform over the band's; |x|, |y| uniform up to the band's
// position scale or, where [train] random_pair_view_widths gives w > 0, up to
// the lesser of that and w half-widths of the nadir view at that altitude;
// lateral velocity components uniform within random_pair_speed_mps, vertical
// in [-random_pair_descent_mps, 0]; v0 as the initial ranges draw it. Views
// that lose the camera are drawn again. Deterministic for a seed.
FrameSet random_state_pairs(const sim::Scenario& s, const sim::Terrain& terrain, int band, int n,
                            std::uint64_t seed);

}  // namespace jezero::trainer
