#pragma once
// How well can a band's extractor locate the lander on flights it never saw?
// A fresh extractor is trained as the trainer trains it (demonstration
// flights, pretrain_estimator) and scored on flights from another seed, per
// altitude bin, beside what always answering "over the target" scores: the
// flights' own RMS horizontal distance from it. A scenario change that
// should help the vision agents (terrain, camera, demonstrator) is judged
// here in minutes, before a full training (docs/training.md).
#include <cstdint>
#include <string>
#include <vector>

#include "nlohmann/json_fwd.hpp"
#include "sim/landing_env.hpp"
#include "trainer/estimator.hpp"

namespace jezero::trainer {

struct ProbeOptions {
  int band = 2;               // 1..3
  int train_flights = 400;    // demonstration flights the extractor learns from
  int held_out_flights = 40;  // flights it is scored on
  int epochs = 3;
  int bins = 4;            // altitude bins across the band
  std::uint64_t seed = 1;  // training flights; held-out flights use seed + 98
  // random-state pairs trained on beside the flights (-1: the scenario's
  // [train] estimator_random_pairs for the band)
  int random_pairs = -1;
  int held_out_pairs = 2000;  // random-state pairs it is also scored on (seed + 99)
};

struct ProbeBin {
  double z_lo_m = 0, z_hi_m = 0;
  int samples = 0;
  double distance_rms_m = 0;     // RMS horizontal distance from the target: the prior's error
  double position_rmse_m = 0;    // horizontal position error of the estimate
  double velocity_rmse_mps = 0;  // 3-D velocity error of the estimate
  // On held-out random-state pairs, whose velocity does not follow from the
  // position: what the estimate is worth off the demonstrated paths.
  int pair_samples = 0;
  double pair_position_rmse_m = 0, pair_velocity_rmse_mps = 0;
};

struct ProbeReport {
  ProbeOptions options;
  EstimatorReport training;    // the estimator's own (held-out-segment) figures
  std::vector<ProbeBin> bins;  // low to high
  int held_out_samples = 0;
  int random_pairs = 0;  // trained on
};

// Flies the demonstrations on `env`, trains (with the random-state pairs of
// trainer/random_pairs.hpp), scores on held-out flights and pairs. The altitude range of
// band k is [0, 30], [30, 400] or [400, 1600] m with the shipped bands
// (read from env.scenario().episode).
ProbeReport probe_estimator(sim::LandingEnv& env, const ProbeOptions& o);

nlohmann::json probe_json(const ProbeReport& r);
std::string probe_markdown(const ProbeReport& r);

}  // namespace jezero::trainer
