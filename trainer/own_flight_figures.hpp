#pragma once
// What a trained agent's estimate and actions are worth on its own flights,
// per altitude bin: the states it reaches itself, not the demonstrator's.
// Run v6's agent 1 estimated its lateral velocity to 2-7 m/s along the
// labeller's descents and to 9-14 m/s along its own (docs/training.md); the
// estimator's validation figures, on demonstrated and DAgger flights, did
// not show that. Run v8's agent 3 located the target to centimetres and
// still touched down at 2-3 m/s: the vertical figures say why (its descent
// speed estimate was 2-5 m/s off). Selection reports these figures for both
// candidate policies.
#include <Eigen/Core>
#include <vector>

#include "nlohmann/json_fwd.hpp"
#include "sim/dynamics.hpp"
#include "sim/scenario.hpp"
#include "trainer/demonstrations.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {

class OwnFlightFigures {
 public:
  OwnFlightFigures(const sim::Scenario& s, int band, int bins = 4);
  // One step from `state`: the estimator head's output `estimate` (scaled
  // as encode_estimator_targets), the action flown and the labeller's.
  void add(const sim::LanderState& state, double v0_mps, const float* estimate,
           const Eigen::Vector3d& action, const Eigen::Vector3d& label);
  // Per bin: samples, lateral position and velocity RMSE of the estimate,
  // RMS lateral |v - v*| (how far the flight is from the field), RMS action
  // error against the labeller and RMS label; the same figures vertically
  // (altitude and descent speed error, with their mean: the bias) and the
  // mean v_z - v*_z; and the hand-overs' median distance from the target and
  // lateral speed.
  nlohmann::json json(const std::vector<HandOver>& handed) const;

 private:
  struct Bin {
    int n = 0;
    double p = 0, v = 0, track = 0, action = 0, label = 0;
    double z = 0, z_sum = 0, vz = 0, vz_sum = 0, track_z_sum = 0, action_z = 0, label_z = 0;
  };
  const sim::Scenario& s_;
  int band_;
  BandScale scale_;
  AltitudeBins altitudes_;
  std::vector<Bin> bins_;
};

}  // namespace jezero::trainer
