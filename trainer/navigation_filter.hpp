#pragma once
// The recovery executive's navigation: what the lander believes its state is
// when the camera is not trusted (issue #5, "fly the last state estimate
// forward with the known thrust and gravity").
//
// Each agent's 16 features were pretrained as a state estimator through a
// linear head (trainer/estimator.hpp); the bundle does not carry that head,
// so it is refitted here by least squares on clean calibration flights. A
// fixed-gain observer then runs every step: it predicts with the lander's
// model (Eqs. 2-8: the commanded thrust, gravity, the tabulated atmosphere
// and fuel flow), corrects position and velocity towards the features'
// estimate while the camera is trusted, and takes the altitude from the
// altimeter that already chooses the agent. While the camera is distrusted
// only the altimeter corrects it.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "sim/baseline_controller.hpp"
#include "sim/dynamics.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {

// Features -> [p / s_p, v / s_v] of one agent band (state_encoding.hpp scales).
struct NavigationHead {
  Eigen::MatrixXd w;  // 6 x (F + 1); the last column is the bias
  Eigen::Vector3d position(const float* features, double position_scale_m) const;
  Eigen::Vector3d velocity(const float* features, double velocity_scale_mps) const;
};

struct ObserverGains {
  double vision = 0.2;     // share of the features' position and velocity taken per step
  double altimeter = 0.5;  // share of the altitude residual / dt added to the vertical speed
};

struct NavigationModel {
  std::vector<NavigationHead> heads;  // heads[k - 1]: agent k
  ObserverGains gains;
  nlohmann::json report;  // the fit's and the gain search's figures
  // The attack detector's P(attack) on every calibration frame (all clean),
  // when fit_navigation was given a monitor: what an alarm threshold for a
  // stated false-alarm rate is calibrated on.
  std::vector<double> clean_p_attack;
};

class NavigationFilter {
 public:
  // Keeps references: all must outlive the filter.
  NavigationFilter(const sim::Scenario& sc, const sim::Dynamics& model, const NavigationModel& m);
  // A new descent with a known initial mass (the loading); no estimate yet.
  void start(double mass_kg);
  // The features' estimate (camera trusted) and the altimeter.
  void correct(int agent, const float* features, double altitude_m);
  // The altimeter alone (camera distrusted).
  void correct_altitude(double altitude_m);
  // One control period forward with the thrust command (N) that was flown.
  void predict(const Eigen::Vector3d& thrust_n);
  bool ready() const { return ready_; }
  const sim::LanderState& estimate() const { return x_; }

 private:
  const sim::Scenario& sc_;
  const sim::Dynamics& model_;
  const NavigationModel& m_;
  sim::LanderState x_;
  double predicted_z_ = 0.0;
  bool ready_ = false, predicted_ = false;
};

// Flies `flights` clean descents (seeds first_seed + i) with the vision
// policy, fits each agent's head on the even flights, measures it on the odd
// ones, and picks the observer gains on the odd ones: those whose
// dead-reckoned estimate, `horizon_steps` after the last trusted frame, gives
// the guidance law the command closest to the one on the true state.
// `p_attack` (may be empty): the detector on a frame's features, by agent.
// `vision_gain` (0: searched too) pins the vision gain; the altimeter gain is
// still chosen. The search scores clean flights alone, where the command error is
// nearly flat in the vision gain, and a gain that trusts each frame less
// also moves less on the attacked frames before the first alarm
// (docs/attacks-and-detector.md, "The navigation filter's vision gain").
// step: of the flight (0 at each flight's first frame), so a monitor that
// reads the change since the step before knows where a flight begins.
using FrameMonitor = std::function<double(int step, int agent, const std::vector<float>& features)>;
NavigationModel fit_navigation(sim::LandingEnv& env, VisionPolicy& policy,
                               const sim::BaselineController& guidance, int flights,
                               std::uint64_t first_seed, int horizon_steps,
                               const FrameMonitor& p_attack = {}, double vision_gain = 0.0);

}  // namespace jezero::trainer
