#pragma once
// Pretraining an agent's feature extractor as a state estimator: the 16
// features, through a linear head, regress the lander's scaled position,
// velocity and the velocity field's target from the frame pair alone. It is
// supervised and cheap, and it gives the features a meaning (SHAP signatures
// gain from it). SAC then flies on these features (docs/training.md).
#include <array>
#include <string>
#include <vector>

#include "nn/layers.hpp"
#include "nn/networks.hpp"
#include "sim/scenario.hpp"
#include "trainer/frame_set.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {

struct EstimatorReport {
  int train_samples = 0, validation_samples = 0, epochs = 0;
  double train_loss = 0;       // mean squared error over the scaled targets, last epoch
  double validation_loss = 0;  // the same on the held-out samples
  std::array<double, kEstimatorTargets> validation_rmse{};  // per target, in scaled units
  // The same on the held-out random-state pairs (trainer/random_pairs.hpp),
  // when the estimator trained with them; the figures above are on flights.
  int pair_train_samples = 0, pair_validation_samples = 0;
  double pair_validation_loss = 0;
  std::array<double, kEstimatorTargets> pair_validation_rmse{};
  double seconds = 0;
};

// Splits the samples of `data` into training and validation by flight
// segment (a run of samples whose previous frame was stored no later than
// the previous sample's I_t), so
// the validation error is that on flights the estimator never saw; frames of
// one flight are nearly alike and a per-sample split would report
// memorisation. A segment is held out when a hash of its first frame's index
// falls below `validation_fraction`: the split of the data already there
// stays the same as DAgger appends flights.
void split_by_flight(const FrameSet& data, double validation_fraction, std::vector<int>& train,
                     std::vector<int>& val);

// Trains `extractor` and `head` (features -> kEstimatorTargets) with Adam on
// MSE for `epochs` passes, from their current weights (so a DAgger round
// continues where the last stopped); `what` names the run in the progress lines.
// `pairs` (may be null) are independent samples trained on beside `data`,
// each its own segment for the split.
EstimatorReport pretrain_estimator(nn::Extractor<float>& extractor, nn::Dense<float>& head,
                                   const FrameSet& data, const sim::TrainParams& p, int epochs,
                                   nn::Rng& rng, const std::string& what,
                                   const FrameSet* pairs = nullptr);

}  // namespace jezero::trainer
