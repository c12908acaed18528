#pragma once
// Flying a bundle's agents with the camera tampered with and the attack
// detector in the loop (paper Fig. 10): per step the active agent acts on the
// pair it receives, DeepSHAP explains its features against that agent's
// background, the detector gives P(attack). The executive's alarm is the
// bundle's rule: at least k of the last n frames with the average of P above
// the agent's threshold. A frame above it never reaches the navigation
// filter. With recovery on, an alarm confirmed by `confirm_alarms` in a row
// makes the executive stop trusting the
// camera for `distrust_steps` steps (renewed while the detector keeps
// firing): it either holds its last trusted
// command, or flies the guidance law on its navigation filter's estimate,
// dead-reckoned with the thrust it commands (trainer/navigation_filter.hpp).
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <vector>

#include "nn/bundle.hpp"
#include "nn/networks.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/frame_attack.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "trainer/navigation_filter.hpp"
#include "trainer/shap_explainer.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {

// Everything of a bundle the attack work uses, rebuilt once.
struct BundleAgents {
  nn::Bundle bundle;
  // Agent k's own network and the draws flown beside it: its band flies,
  // and is attacked through, their mean action (trainer::band_actors).
  BandActors band;
  // Per agent, against its own background: agent k's own network's head, as
  // its features are the ones the background and the detector know (also in
  // an ensemble, docs/model-bundle.md).
  std::vector<ShapExplainer> explainers;
  // Refuses (InputError) agents trained on other frame gaps than `sc` makes.
  static BundleAgents load(const std::filesystem::path& dir, const sim::Scenario& sc);
};

// The bundle's detectors as networks, in b.detectors' order.
std::vector<nn::Detector<float>> bundle_detectors(const nn::Bundle& b);

// SHAP matrix -> the agent's detector -> P(attack), batch 1.
class DetectorMonitor {
 public:
  // The bundle's detectors: one for every agent, or agent k's own.
  explicit DetectorMonitor(const nn::Bundle& b);
  // shap: A x F (row a = action a) of agent `agent` (1-based); previous:
  // the same agent's at the step before (shap itself at a descent's first
  // step or a hand-over), read only when reads_change(). An agent the
  // bundle does not have is std::out_of_range.
  double p_attack(int agent, const nn::Mat<float>& shap, const nn::Mat<float>& previous);
  // No step before: a change of zero.
  double p_attack(int agent, const nn::Mat<float>& shap) { return p_attack(agent, shap, shap); }
  // One descent's frames in order, as the flight executive sees them: the
  // previous matrix is the last one given, if it was `agent`'s at step - 1.
  // observe() remembers a frame without judging it.
  double next(int step, int agent, const nn::Mat<float>& shap);
  void observe(int step, int agent, const nn::Mat<float>& shap);
  bool reads_change() const { return reads_change_; }
  // The alarm threshold of the detector that watches `agent`.
  double threshold(int agent) const;
  // The executive alarms on an exponential average of P, the newest
  // frame's weight this (the bundle's alarm_average_weight; 1: none).
  double alarm_weight() const { return alarm_weight_; }
  // ...and declares an attack when at least alarm_at_least() of the last
  // alarm_of_last() frames were above the threshold (the bundle's).
  int alarm_at_least() const { return alarm_at_least_; }
  int alarm_of_last() const { return alarm_of_last_; }

 private:
  std::vector<nn::Detector<float>> detectors_;
  std::vector<std::size_t> of_agent_;  // [k - 1]: the detector that watches agent k
  std::vector<double> threshold_;      // [k - 1]: agent k's detector's
  double alarm_weight_ = 1.0;
  int alarm_at_least_ = 1, alarm_of_last_ = 1;
  bool reads_change_ = false;
  nn::Detector<float>::Pass pass_;
  nn::Mat<float> column_;
  nn::Mat<float> last_;  // the stream's last matrix
  int last_step_ = -2, last_agent_ = 0;
};

struct FrameRecord {
  int step = 0;
  int agent = 1;
  bool attacked = false;                                       // inside the tamper's window
  double p_attack = std::numeric_limits<double>::quiet_NaN();  // NaN without a detector
  // The average of p_attack over this flight's monitored frames
  // (DetectorMonitor::alarm_weight), which the alarm compares.
  double p_average = std::numeric_limits<double>::quiet_NaN();
  bool above = false;           // p_average above the agent's threshold: this frame is suspect
  bool alarm = false;           // the executive's verdict: k of the last n frames above it
  bool distrusted = false;      // the executive flew its recovery command
  std::vector<float> features;  // when keep_features
};

enum class Recovery {
  kNone,
  kHoldCommand,    // the last command flown while the camera was trusted
  kDeadReckoning,  // the guidance law on the navigation filter's estimate
};

struct LoopOptions {
  sim::CameraTamper* tamper = nullptr;
  sim::TamperWindow window;  // which steps count as attacked
  int stop_at_step = -1;     // end the flight once env.steps() reaches it (-1: fly it out)
  DetectorMonitor* monitor = nullptr;
  bool monitor_only_in_window = false;  // skip SHAP outside the window (cost)
  Recovery recovery = Recovery::kNone;
  int distrust_steps = 0;  // after a confirmed alarm
  // Consecutive suspect frames (FrameRecord::above) that start the distrust
  // (a persistence check against the detector's isolated false alarms);
  // while distrusting, one renews. A suspect frame is never flown: its step
  // flies the recovery command.
  int confirm_alarms = 1;
  // Count the executive's alarms (FrameRecord::alarm, the bundle's k of n)
  // instead of suspect frames. Measured: it starts the distrust later and
  // lands fewer attacked descents (docs/attacks-and-detector.md).
  bool distrust_on_alarm = false;
  // The agent bands (bit k - 1: agent k) in which an alarm makes the
  // executive distrust the camera; elsewhere the agents fly on.
  unsigned recovery_bands = 0b111;
  // The executive counts a frame as suspect (FrameRecord::above, at the
  // agent's detector threshold) only when P(attack) is above this floor too
  // (NaN: no floor).
  double recovery_threshold = std::numeric_limits<double>::quiet_NaN();
  // kDeadReckoning: the filter (it also runs, unused, under the other modes
  // when given) and the law flown on its estimate.
  NavigationFilter* navigation = nullptr;
  const sim::BaselineController* guidance = nullptr;
  bool keep_features = false;
};

struct LoopResult {
  sim::Outcome outcome = sim::Outcome::kRunning;  // kRunning when stopped early
  int steps = 0;
  std::vector<FrameRecord> frames;
  bool landed() const { return outcome == sim::Outcome::kLanded; }
};

LoopResult fly_in_loop(sim::LandingEnv& env, std::uint64_t seed, BundleAgents& agents,
                       VisionPolicy& policy, const LoopOptions& options);

}  // namespace jezero::trainer
