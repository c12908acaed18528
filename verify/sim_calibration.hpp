#pragma once
// Frames from simulated flights, and the calibration that `jezero codegen
// --calibration sim`, `jezero verify` and `jezero pipeline` generate with
// (one procedure, so that the verified code is the generated code; codegen/
// itself may not use sim/). `jezero wcet` and `jezero bench infer` take
// their activation inputs from the same flights (app/flight_inputs.cpp).
//
// Why the bundle's own agents fly: formats are chosen from calibration
// maxima, and a trained bundle's agents fly into states (and so frames) that
// the baseline controller's descents never show; calibrated on the baseline
// alone, tensors saturate there in closed loop (docs/verify.md, measured).
#include <cstdint>
#include <string>
#include <vector>

#include "codegen/codegen.hpp"
#include "nn/bundle.hpp"
#include "sim/scenario.hpp"

namespace jezero::verify {

enum class FramePilot {
  kAgents,    // the bundle's float agents, switching by altitude band
  kBaseline,  // sim::BaselineController on the true state
};
std::string to_string(FramePilot p);

// One step's frame pair as the flight computer received it.
struct FlightFrame {
  std::vector<std::uint8_t> t, prev;  // HWC RGB uint8, px * px * 3 bytes each
  double altitude_m = 0.0;            // m, when the pair was taken
  int agent = 1;                      // the simulator's band agent
  double eps_255 = 0.0;               // FGSM strength in 1/255 (0: clean)
  FramePilot pilot = FramePilot::kAgents;
  int flight = 0;  // index in the plan's flight order
  int step = 0;
};

// Every initial state is flown three times:
//  1. by the float agents (as `jezero eval` and the closed loop fly them:
//     an ensemble band flies its networks' mean action), clean;
//  2. by the same agents under FGSM on every step through the band's
//     networks (on their mean action) at eps_255[state mod n], flying on
//     the attacked pair (as an attacked episode of `jezero verify` does);
//  3. by the baseline controller, for the envelope the agents do not reach:
//     every step's pair recorded clean, and every attack_every-th step also
//     attacked by FGSM (eps cycling over the steps; the baseline flies on the
//     true state, so the attack does not change its flight).
struct FlightPlan {
  int initial_states = 10;
  std::uint64_t seed = 1000;  // see flight_frame_seed
  std::vector<double> eps_255 = {1.0, 5.0, 10.0, 15.0, 20.0};
  int attack_every = 1;  // baseline steps per attacked copy
};

// The simulator seed of initial state i: (seed + i) with bit 61 set. Training
// seeds have bit 63 set (trainer::training_seed), the detector's data-set
// flights bit 62 (trainer/shap_dataset.cpp), and every evaluation seed a user
// types (`jezero eval` 1e6.., `verify` 2e6.., `experiment` 3e6..) is below
// 2^61: no evaluation ever flies a calibration or WCET-input state.
std::uint64_t flight_frame_seed(std::uint64_t seed, int state);

// Every step of every flight of the plan, in plan order (state, then the
// three flights above, then step). Deterministic in (scenario, bundle, plan).
std::vector<FlightFrame> fly_frames(const sim::Scenario& sc, const nn::Bundle& b,
                                    const FlightPlan& plan);

// One line for reports: what fly_frames flew.
std::string describe(const FlightPlan& plan, const std::string& scenario_label);

// Names the procedure below in cache keys (verify/flight_build.cpp): bump it
// whenever the frames it gives for the same settings change.
inline constexpr const char* kSimCalibrationVersion = "sim-2: agents, FGSM, baseline; extremes";

struct CalibrationSettings {
  int frames = 200;   // clean frame pairs (as many attacked ones are added)
  int episodes = 10;  // initial states, each flown as FlightPlan says
  std::uint64_t seed = 1000;
  int shap_frames = 64;
};

// The calibration frames: `frames` clean pairs and `frames` FGSM pairs (or
// more, when more distinct pairs hold a tensor's maximum) from
// the flights of FlightPlan{episodes, seed, scenario's [detector] eps_255}
// (see sim_calibration.cpp for how they are chosen). `scenario_label` is how
// the report names the scenario (its path).
codegen::Calibration sim_calibration(const sim::Scenario& sc, const std::string& scenario_label,
                                     const nn::Bundle& b, const CalibrationSettings& s);

// The same choice from pairs already flown (`jezero wcet` calibrates on the
// flights its inputs come from); `source` says what flew them (describe()).
codegen::Calibration calibration_from(const std::vector<FlightFrame>& flown, const nn::Bundle& b,
                                      int frames, const std::string& source);

}  // namespace jezero::verify
