#pragma once
// Noisy flights of the baseline controller, split by agent band: the state
// estimators' data sets, the demonstrations that seed each agent's replay
// buffer, and the states at which each band is entered (the hand-overs).
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "sim/landing_env.hpp"
#include "trainer/frame_chain.hpp"
#include "trainer/frame_set.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {

struct HandOver {
  sim::LanderState state;
  double v0_mps = 0;
};

// One demonstrated step of a band: observation (cur, prev), action, reward,
// next frame; indices into the band's FrameSet.
struct DemoStep {
  std::int32_t cur = 0, prev = 0, next = 0;
  std::int32_t next_prev = 0;  // the previous frame of the next observation
  float state[kCriticStateDim] = {}, next_state[kCriticStateDim] = {};
  float action[3] = {};         // as flown: the baseline's plus exploration noise
  float expert_action[3] = {};  // the baseline's own (behaviour-cloning target)
  float reward = 0;
  bool terminal = false;
};

struct BandData {
  FrameSet frames;                // estimator samples: (cur, prev) -> targets
  std::vector<DemoStep> steps;    // in flight order
  std::vector<HandOver> entries;  // where flights entered the band
};

// A band's frames, samples and steps (not its entries) in the trainer's
// archive format (trainer/archive.hpp).
void save_band(std::ostream& o, const BandData& b);
BandData load_band(std::istream& in);

// Stores the step just flown in band k from `before` with the observation
// `chain` refers to into `data`: the estimator sample of `before`, the new
// current frame (pushed onto `chain`), and a DemoStep with `action` as flown
// and the baseline's own `expert`.
void record_step(BandData& data, const sim::LandingEnv& env, int k, const sim::LanderState& before,
                 FrameChain<std::int32_t>& chain, const Eigen::Vector3d& action,
                 const Eigen::Vector3d& expert, const sim::StepResult& r);
// Opens a segment of band data at the environment's observation.
void enter_segment(BandData& data, const sim::LandingEnv& env, FrameChain<std::int32_t>& chain);

// How a flight of band k ended at step result r ("handed_over",
// "climbed_out" or the outcome's name), or "" while it goes on in the band.
std::string band_exit(const sim::StepResult& r, int k);

// Flies `episodes` episodes (seeds derived from `seed`) with the baseline
// plus AR(1) noise of std `noise` on the normalised action; returns one
// BandData per agent.
std::vector<BandData> collect_demonstrations(sim::LandingEnv& env, int episodes, double noise,
                                             std::uint64_t seed);

// Training episode seeds: bit 63 set, so that no evaluation seed a user
// gives (below 2^63) is ever trained on.
std::uint64_t training_seed(std::uint64_t run_seed, std::uint64_t stream, std::uint64_t index);

}  // namespace jezero::trainer
