#pragma once
// The reference controller: tracks the velocity field of Eq. 16 (its
// self-consistent value, steady_target_velocity) from the true state with a
// first-order velocity loop, compensating gravity and drag. It shows the scenario can be landed and
// is what the learned, vision-only agents are compared with.
#include <Eigen/Core>
#include <vector>

#include "sim/dynamics.hpp"
#include "sim/scenario.hpp"

namespace jezero::sim {

class BaselineController {
 public:
  // Keeps references: both must outlive the controller.
  BaselineController(const Scenario& scenario, const Dynamics& dynamics);
  // The trainer's labeller (demonstrations, DAgger, the recovery's guidance):
  // the same law with the velocity-loop time constant of [train]
  // label_time_constant_s chosen per agent band by the altitude of the state,
  // and a field that touches down at [train] label_touchdown_speed_mps.
  static BaselineController labeller(const Scenario& scenario, const Dynamics& dynamics);

  // The thrust command (N) for state s of a descent that began at speed v0.
  Eigen::Vector3d thrust(const LanderState& s, double v0_mps) const;
  // The same as a normalised action in [-1,1]^3 (inverse of Dynamics::thrust_from_action).
  Eigen::Vector3d action(const LanderState& s, double v0_mps) const;

 private:
  BaselineController(const Scenario& scenario, const Dynamics& dynamics,
                     std::vector<double> time_constant_per_band_s, double touchdown_speed_mps);

  const Scenario& scenario_;
  const Dynamics& dynamics_;
  std::vector<double> time_constant_s_;  // per band
  RewardParams field_;                   // the reward's field, or the labeller's
};

}  // namespace jezero::sim
