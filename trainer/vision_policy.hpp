#pragma once
// Flies the three agents from the camera alone (paper Fig. 6): the agent of
// the current altitude band maps the frame pair [I_t, I_(t-1)] to its mean
// action; the altitude only chooses the agent.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "nn/bundle.hpp"
#include "nn/networks.hpp"
#include "sim/landing_env.hpp"

namespace jezero::trainer {

// Runs an actor on a frame pair as the camera gives it (HWC RGB uint8):
// converts both frames to the bundle's input layout and calls the batch-1
// flight path, reusing its buffers.
class FrameActor {
 public:
  explicit FrameActor(int px);
  // Writes features() and action() of `actor` on (current, previous).
  void run(nn::Actor<float>& actor, const std::uint8_t* current, const std::uint8_t* previous);
  const std::vector<float>& features() const { return features_; }
  const float* action() const { return action_; }

 private:
  int px_;
  std::vector<float> frame_t_, frame_prev_, features_;
  float action_[3] = {};
};

// The mean action of `actor` and the draws flown beside it (an ensemble,
// nn::AgentModel::ensemble; none: the actor's own action) on one frame pair.
// `run` is left with the actor's features, what DeepSHAP explains; `member`
// is scratch for the draws.
Eigen::Vector3d mean_action(FrameActor& run, FrameActor& member, nn::Actor<float>& actor,
                            std::span<nn::Actor<float>> draws, const std::uint8_t* current,
                            const std::uint8_t* previous);

// The actors of a bundle's agents: actors[k - 1] is agent k's network,
// ensembles[k - 1] the other draws flown beside it (nn::AgentModel::ensemble;
// empty, or one list per agent).
struct BandActors {
  std::vector<nn::Actor<float>> actors;
  std::vector<std::vector<nn::Actor<float>>> ensembles;
  nn::Actor<float>& actor(int agent) { return actors.at(static_cast<std::size_t>(agent - 1)); }
  // Agent k's draws; none without ensembles.
  std::span<nn::Actor<float>> draws(int agent) {
    return ensembles.empty() ? std::span<nn::Actor<float>>{}
                             : std::span(ensembles.at(static_cast<std::size_t>(agent - 1)));
  }
  // std::invalid_argument naming `who` unless there are actors and the
  // ensembles are empty or one list per agent.
  void check(const char* who) const;
};
BandActors band_actors(const nn::Bundle& b);

class VisionPolicy {
 public:
  // actors[k - 1] flies agent k's band; with ensembles[k - 1] not empty, the
  // band's action is the mean of its actor's and theirs.
  VisionPolicy(BandActors agents, int px);
  VisionPolicy(std::vector<nn::Actor<float>> actors, int px,
               std::vector<std::vector<nn::Actor<float>>> ensembles = {})
      : VisionPolicy(BandActors{std::move(actors), std::move(ensembles)}, px) {}
  Eigen::Vector3d act(const sim::LandingEnv& env);
  // The features of the last act() (what DeepSHAP explains): those of the
  // band's actor, also in an ensemble.
  const std::vector<float>& last_features() const { return run_.features(); }
  nn::Actor<float>& actor(int agent) { return band_.actor(agent); }

 private:
  BandActors band_;
  FrameActor run_, member_;
};

}  // namespace jezero::trainer
