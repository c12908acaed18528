#pragma once
// One closed-loop episode flown by the bundle's float networks or by the
// generated fixed-point code (docs/verify.md). Both controllers run on every
// step on the same frame pair (attacked on attacked episodes); one of them,
// the pilot, flies. So every step compares the two on identical inputs:
// thrust command against the generator's stated bound, agent choice, and the
// detector's decision (monitor_step against nn::deep_shap + the float
// detector), while the landings of the two pilots are flown from the same
// initial states.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/bundle.hpp"
#include "nn/networks.hpp"
#include "nn/runner.hpp"
#include "sim/landing_env.hpp"
#include "target/alarm_filter.hpp"
#include "trainer/attack_gradient.hpp"
#include "trainer/vision_policy.hpp"
#include "verify/attack.hpp"
#include "verify/flight_library.hpp"

namespace jezero::verify {

enum class Pilot { kFloat, kFixed };
std::string to_string(Pilot p);

// Per-step comparisons of one episode; sums so that episodes combine exactly.
struct StepTally {
  std::int64_t steps = 0;
  std::array<double, 3> thrust_error_max_n{};     // N, per axis (x, y, z), over steps
  double thrust_error_sum_n = 0;                  // N, over axes and steps
  std::int64_t steps_over_bound = 0;              // any axis above the stated max
  std::int64_t agent_mismatches = 0;              // select_agent != the simulator's band
  std::int64_t detector_steps = 0;                // steps both detectors ran on
  std::int64_t detector_agree = 0;                // same attack decision
  std::int64_t float_flags = 0, fixed_flags = 0;  // steps declared attacked
  double p_attack_error_max = 0;                  // |P_fixed - P_float|

  void add(const StepTally& o);
  nlohmann::json to_json() const;
  static StepTally from_json(const nlohmann::json& j);
};

struct EpisodeResult {
  std::int64_t run = 0;  // index in the campaign's plan
  std::uint64_t seed = 0;
  Pilot pilot = Pilot::kFloat;
  Attack attack;
  std::string outcome;
  bool landed = false;
  double touchdown_error_m = 0, touchdown_speed_mps = 0, fuel_kg = 0;
  double time_s = 0;  // s, flight time
  StepTally tally;

  nlohmann::json to_json() const;
  static EpisodeResult from_json(const nlohmann::json& j);
};

// Thrust-error bound the tally counts against (N, any axis).
struct LoopSettings {
  double thrust_error_bound_n = 0;
  // Both detectors run on steps 0, k, 2k, ... of every flight (1: every
  // step). The detectors do not steer, so this thins their comparison
  // without changing any flight; DeepSHAP is most of a step's cost.
  int detector_every = 1;
};

class ClosedLoop {
 public:
  // Throws InputError when the flight library was not generated for this
  // bundle's shapes.
  ClosedLoop(const sim::Scenario& sc, std::shared_ptr<const sim::Terrain> terrain,
             const nn::Bundle& bundle, const std::string& bundle_label, const FlightLibrary& lib,
             const LoopSettings& settings);
  EpisodeResult fly(std::int64_t run, std::uint64_t seed, Pilot pilot, const Attack& attack);

 private:
  struct FloatDecision {
    double p_attack = 0;
    bool attack = false;
  };
  // The float detector on agent `agent`'s features; phi_out gets their SHAP
  // matrix, row-major. before: the same agent's matrix one step before, or nullptr (a
  // change of zero), read when the bundle's detectors read the change.
  FloatDecision float_detector(int agent, const std::vector<float>& features,
                               const std::vector<double>* before, std::vector<double>& phi_out);
  // The float twin of target::AlarmFilter (NaN: no frame yet this descent)
  // and the same persistence check on its verdicts.
  struct FloatAlarm {
    double average = std::numeric_limits<double>::quiet_NaN();
    target::AlarmPersistence persistence;
    bool update(double p, double weight, double threshold, int at_least, int of_last);
  };

  sim::LandingEnv env_;
  const FlightLibrary& lib_;
  LoopSettings settings_;
  // Agent k's own network and the draws flown beside it: the float pilot
  // flies their mean action, and FGSM attacks it.
  trainer::BandActors band_;
  std::vector<nn::Mlp<double>> heads_;         // agent k's own network's head, for DeepSHAP
  std::vector<nn::Runner<double>> detectors_;  // [detector_of_[k - 1]] watches agent k
  std::vector<std::size_t> detector_of_;
  std::vector<nn::Background> backgrounds_;  // agent k's DeepSHAP background
  std::vector<double> threshold_;
  double alarm_weight_ = 1.0;                   // the bundle's alarm_average_weight
  int alarm_at_least_ = 1, alarm_of_last_ = 1;  // the bundle's alarm_k_of_n
  bool reads_change_ = false;                   // the bundle's detector_reads_change
  nn::ActionScaling scaling_;
  trainer::FrameActor frame_actor_;  // the band's own network: its features are explained
  trainer::FrameActor draw_actor_;   // scratch for the draws (trainer::mean_action)
  std::vector<std::uint8_t> frame_t_, frame_prev_;
  FgsmFrames fgsm_;  // what the calibration flights attack with too
  std::vector<std::int16_t> features_q_, actions_q_, shap_q_;
};

}  // namespace jezero::verify
