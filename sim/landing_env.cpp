#include "sim/landing_env.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim/frame_attack.hpp"

namespace jezero::sim {
LandingEnv::LandingEnv(const Scenario& scenario, std::shared_ptr<const Terrain> terrain)
    : scenario_(scenario),
      terrain_(std::move(terrain)),
      dynamics_(scenario.lander, Atmosphere::from_csv(scenario.atmosphere.table)),
      camera_(scenario.camera, *terrain_) {
  const int n = scenario.camera.image_px;
  obs_.current = cv::Mat(n, n, CV_8UC3, cv::Scalar::all(0));
  obs_.previous = cv::Mat(n, n, CV_8UC3, cv::Scalar::all(0));
  const auto& gap = scenario.episode.frame_gap_steps;
  history_.resize(static_cast<std::size_t>(*std::max_element(gap.begin(), gap.end()) + 1));
  for (auto& m : history_) m = cv::Mat(n, n, CV_8UC3, cv::Scalar::all(0));
}

double LandingEnv::take_frame() {
  const double black = camera_.render(state_.p_m, obs_.current);
  const int slots = static_cast<int>(history_.size());
  newest_ = (newest_ + 1) % slots;
  obs_.current.copyTo(history_[static_cast<std::size_t>(newest_)]);
  ++taken_;
  const int gap = scenario_.episode.frame_gap_steps[static_cast<std::size_t>(agent() - 1)];
  previous_back_ = std::min(gap, taken_ - 1);
  recent_frame(previous_back_).copyTo(obs_.previous);
  return black;
}

const cv::Mat& LandingEnv::recent_frame(int steps_back) const {
  const int slots = static_cast<int>(history_.size());
  if (steps_back < 0 || steps_back >= std::min(slots, taken_)) {
    throw std::out_of_range("LandingEnv::recent_frame: " + std::to_string(steps_back) +
                            " steps back, " + std::to_string(std::min(slots, taken_) - 1) +
                            " kept");
  }
  return history_[static_cast<std::size_t>((newest_ - steps_back + slots) % slots)];
}

const Observation& LandingEnv::reset(std::uint64_t seed) {
  const LanderState s = sample_initial_state(scenario_, seed);
  return reset_to(s, s.v_mps.norm());
}

const Observation& LandingEnv::reset_to(const LanderState& state, double v0_mps) {
  state_ = state;
  v0_ = v0_mps;
  steps_ = 0;
  last_ = StepResult{};
  last_.agent = agent();
  taken_ = 0;
  last_.black_fraction = take_frame();  // no earlier frame: I_(t-1) = I_t
  apply_tamper();
  return observation();
}

void LandingEnv::apply_tamper() {
  if (tamper_ == nullptr) return;
  obs_.current.copyTo(seen_.current);
  obs_.previous.copyTo(seen_.previous);
  tamper_->tamper(*this, obs_, seen_);
}

const StepResult& LandingEnv::step(const Eigen::Vector3d& action) {
  return step_thrust(dynamics_.thrust_from_action(action));
}

bool LandingEnv::touched_ground() const {
  return state_.p_m.z() <= terrain_->height_m(state_.p_m.x(), state_.p_m.y());
}

void LandingEnv::fall_without_fuel() {
  // No control is left: fly the fall out so the touchdown state is known.
  const double dt = scenario_.lander.control_period_s / scenario_.lander.physics_substeps;
  while (!touched_ground() && state_.time_s < scenario_.episode.max_time_s) {
    dynamics_.step(state_, Eigen::Vector3d::Zero(), dt);
  }
}

const StepResult& LandingEnv::step_thrust(const Eigen::Vector3d& thrust_n) {
  StepResult r;
  const LanderParams& lp = scenario_.lander;
  const double dt = lp.control_period_s / lp.physics_substeps;

  // Dynamics (Eqs. 2-8), sub-stepped; contact ends the step early.
  bool contact = false;
  for (int i = 0; i < lp.physics_substeps && !contact; ++i) {
    const StepForces f = dynamics_.step(state_, thrust_n, dt);
    r.forces.thrust_n += f.thrust_n / lp.physics_substeps;
    r.forces.drag_n += f.drag_n / lp.physics_substeps;
    r.forces.fuel_used_kg += f.fuel_used_kg;
    r.forces.mach = f.mach;
    contact = touched_ground();
  }
  const bool out_of_fuel = !contact && dynamics_.propellant_kg(state_) <= 0.0;
  if (out_of_fuel) fall_without_fuel();
  ++steps_;

  r.black_fraction = take_frame();
  apply_tamper();
  const bool lost = !contact && r.black_fraction >= scenario_.camera.lost_black_fraction;

  r.reward = compute_reward(scenario_.reward, state_.p_m, state_.v_mps, v0_, r.forces.fuel_used_kg,
                            lost, contact);
  if (contact) {
    r.outcome = is_soft_landing(scenario_.reward, state_.p_m, state_.v_mps) ? Outcome::kLanded
                                                                            : Outcome::kCrashed;
  } else if (out_of_fuel) {
    r.outcome = Outcome::kOutOfFuel;
  } else if (lost) {
    r.outcome = Outcome::kLost;
  } else if (state_.time_s >= scenario_.episode.max_time_s - 1e-9) {
    r.outcome = Outcome::kTimeLimit;
  }
  r.agent = agent();
  last_ = r;
  return last_;
}

}  // namespace jezero::sim
