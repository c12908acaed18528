#include "sim/baseline_controller.hpp"

#include <utility>

#include "sim/episode.hpp"
#include "sim/reward.hpp"

namespace jezero::sim {

BaselineController::BaselineController(const Scenario& scenario, const Dynamics& dynamics)
    : BaselineController(scenario, dynamics,
                         std::vector<double>(3, scenario.baseline.velocity_time_constant_s),
                         -scenario.reward.v_offset_low_mps) {}

BaselineController BaselineController::labeller(const Scenario& scenario,
                                                const Dynamics& dynamics) {
  return {scenario, dynamics, scenario.train.label_time_constant_s,
          scenario.train.label_touchdown_speed_mps};
}

BaselineController::BaselineController(const Scenario& scenario, const Dynamics& dynamics,
                                       std::vector<double> time_constant_per_band_s,
                                       double touchdown_speed_mps)
    : scenario_(scenario),
      dynamics_(dynamics),
      time_constant_s_(std::move(time_constant_per_band_s)),
      field_(scenario.reward) {
  // Below the switch the field is vertical and its descent speed never drops
  // under -v_offset_low_mps (reward.cpp, steady_target_velocity).
  field_.v_offset_low_mps = -touchdown_speed_mps;
}

Eigen::Vector3d BaselineController::thrust(const LanderState& s, double v0) const {
  // The field's direction at a point k times further out laterally: the
  // lander then closes its lateral offset faster than its height, which keeps
  // the landing site in the nadir camera's view (docs/simulator.md).
  const double k =
      s.p_m.z() > scenario_.reward.field_switch_alt_m ? scenario_.baseline.lateral_gain : 1.0;
  const Eigen::Vector3d p_field(k * s.p_m.x(), k * s.p_m.y(), s.p_m.z());
  const Eigen::Vector3d vt = steady_target_velocity(field_, p_field, v0);
  const Eigen::Vector3d drag = dynamics_.drag(s.v_mps, s.p_m.z(), nullptr);
  const auto band = static_cast<std::size_t>(agent_for_altitude(scenario_.episode, s.p_m.z()) - 1);
  const Eigen::Vector3d accel = (vt - s.v_mps) / time_constant_s_.at(band) +
                                Eigen::Vector3d(0, 0, dynamics_.lander().gravity_mps2);
  return dynamics_.clamp_thrust(s.mass_kg * accel - drag);
}

Eigen::Vector3d BaselineController::action(const LanderState& s, double v0) const {
  const Eigen::Vector3d f = thrust(s, v0);
  const LanderParams& l = dynamics_.lander();
  return {f.x() / l.thrust_xy_max_n, f.y() / l.thrust_xy_max_n,
          2.0 * f.z() / l.thrust_z_max_n - 1.0};
}

}  // namespace jezero::sim
