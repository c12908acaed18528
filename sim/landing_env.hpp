#pragma once
// LandingEnv: one landing episode, stepped at the control period. step()
// reads as the paper's Fig. 1 data flow: action -> thrust -> dynamics (with
// atmosphere and drag) -> ground contact -> camera -> reward -> outcome.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/camera.hpp"
#include "sim/dynamics.hpp"
#include "sim/episode.hpp"
#include "sim/reward.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::sim {

// Paper Eq. 13: [I_t, I_(t-1)], each image_px x image_px RGB uint8 (CV_8UC3).
// I_(t-1) is the frame [episode] frame_gap_steps of the flying agent back,
// or the oldest since the episode start when fewer were taken.
struct Observation {
  cv::Mat current;
  cv::Mat previous;
};

class CameraTamper;  // sim/frame_attack.hpp

struct StepResult {
  RewardTerms reward;
  Outcome outcome = Outcome::kRunning;
  int agent = 1;              // band of the state after the step
  double black_fraction = 0;  // of the new current frame
  StepForces forces;          // thrust actually applied, drag, fuel used
};

class LandingEnv {
 public:
  // The terrain is shared: several environments (and cameras) may fly over one.
  LandingEnv(const Scenario& scenario, std::shared_ptr<const Terrain> terrain);

  // A new descent from the scenario's initial ranges.
  const Observation& reset(std::uint64_t seed);
  // Continues a descent from a handed-over state (agent k from agent k-1);
  // v0_mps is the speed at the start of the whole descent (Eq. 16).
  const Observation& reset_to(const LanderState& state, double v0_mps);

  // One control period with a normalised action in [-1,1]^3.
  const StepResult& step(const Eigen::Vector3d& action);
  // The same with a thrust command in newtons (clamped per axis).
  const StepResult& step_thrust(const Eigen::Vector3d& thrust_n);

  // What the agent receives: the camera's pair, or what a tamper made of it.
  const Observation& observation() const { return tamper_ != nullptr ? seen_ : obs_; }
  // The camera's own pair, whatever a tamper does.
  const Observation& true_observation() const { return obs_; }
  // Puts `t` (not owned; nullptr removes it) between the camera and the agent
  // from the next render on (until then the agent sees the true pair).
  void set_camera_tamper(CameraTamper* t) {
    tamper_ = t;
    obs_.current.copyTo(seen_.current);
    obs_.previous.copyTo(seen_.previous);
  }
  // How many control periods back the observation's previous frame was
  // taken (0 on the first step of an episode).
  int previous_steps_back() const { return previous_back_; }
  // The camera's frame `steps_back` periods ago (0: the current one), for
  // 0 <= steps_back <= previous_steps_back() at least.
  const cv::Mat& recent_frame(int steps_back) const;
  const LanderState& state() const { return state_; }
  const StepResult& last() const { return last_; }
  double v0_mps() const { return v0_; }
  int steps() const { return steps_; }
  bool done() const { return last_.outcome != Outcome::kRunning; }
  int agent() const { return agent_for_altitude(scenario_.episode, state_.p_m.z()); }

  const Scenario& scenario() const { return scenario_; }
  const Dynamics& dynamics() const { return dynamics_; }
  const Terrain& terrain() const { return *terrain_; }
  Camera& camera() { return camera_; }

 private:
  bool touched_ground() const;
  void fall_without_fuel();
  void apply_tamper();
  double take_frame();  // renders I_t, keeps it, picks I_(t-1); the black fraction

  Scenario scenario_;
  std::shared_ptr<const Terrain> terrain_;
  Dynamics dynamics_;
  Camera camera_;
  LanderState state_;
  double v0_ = 0.0;
  int steps_ = 0;
  Observation obs_;
  std::vector<cv::Mat> history_;  // ring of the newest max(frame_gap_steps) + 1 frames
  int newest_ = 0;                // history_ slot of the current frame
  int taken_ = 0;                 // frames since the episode start
  int previous_back_ = 0;
  Observation seen_;  // what a tamper left for the agent
  CameraTamper* tamper_ = nullptr;
  StepResult last_;
};

}  // namespace jezero::sim
