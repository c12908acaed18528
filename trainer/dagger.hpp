#pragma once
// DAgger (Ross, Gordon and Bagnell 2011) for one agent band. Cloning the
// baseline from its own flights leaves the vision agent off the states it
// reaches itself: its estimator was never trained there and its errors
// compound (docs/training.md, exp3: the cloned agents land 0 of 300). Each
// round flies the current vision agent (each step handed to the baseline
// with probability beta^r), labels every state it visits with the baseline's
// action and the true state, and retrains the estimator and the actor head on
// all data so far.
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "nn/layers.hpp"
#include "nn/networks.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "trainer/demonstrations.hpp"
#include "trainer/sac.hpp"

namespace jezero::trainer {

// The frozen extractor's features of every sample of `frames` (F x N).
nn::Mat<float> features_of(const nn::Extractor<float>& extractor, const FrameSet& frames);

// Behaviour cloning of the actor head: sample i's features (column i) to the
// expert action of steps[i]; returns the last mini-batch's action MSE.
double clone_expert(Sac& sac, const nn::Mat<float>& features, const std::vector<DemoStep>& steps,
                    int updates, int batch, nn::Rng& rng);

struct OnPolicyFlights {
  std::map<std::string, int> outcomes;  // handed_over, climbed_out, landed, crashed, ...
  int steps = 0;                        // samples added
};

// Flies `episodes` episodes of agent k's band with `actor` from the camera,
// each step replaced by the baseline's action with probability
// `expert_share`, until the lander leaves the band or the episode ends;
// `reset(e)` starts episode e. Every step goes into `data` (frames, estimator
// targets, a DemoStep with the baseline's label).
OnPolicyFlights fly_and_label(sim::LandingEnv& env, int k, nn::Actor<float>& actor,
                              const sim::BaselineController& expert, double expert_share,
                              int episodes, const std::function<void(int)>& reset, BandData& data,
                              nn::Rng& rng);

// The best DAgger iterate so far by its validation flights' goal count
// (hand-overs in view, or landings). Ties go to the later iterate: it was
// trained on more of the agent's own states.
class BestIterate {
 public:
  // From the rounds a checkpoint's report holds (their "validation").
  static BestIterate from_rounds(const nlohmann::json& rounds);
  // True when the iterate trained on `after` rounds is now the best.
  bool offer(int after, int goal_count);
  int after() const { return after_; }
  int goal_count() const { return count_; }

 private:
  int after_ = -1, count_ = -1;
};

}  // namespace jezero::trainer
