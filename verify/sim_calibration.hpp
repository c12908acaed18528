#pragma once
// The calibration frames `jezero codegen --calibration sim` uses (the
// baseline controller flies descents; frames are taken evenly from them,
// plus their stand-in attacked copies), so that `jezero verify` and
// `jezero pipeline` generate the same code as `jezero codegen` (which calls
// this; codegen/ itself may not use sim/).
#include <cstdint>
#include <string>

#include "codegen/codegen.hpp"
#include "sim/scenario.hpp"

namespace jezero::verify {

struct CalibrationSettings {
  int frames = 200;  // clean frame pairs (as many attacked stand-ins are added)
  int episodes = 10;
  std::uint64_t seed = 1000;
  int shap_frames = 64;
};

// `scenario_label` is how the report names the scenario (its path).
codegen::Calibration sim_calibration(const sim::Scenario& sc, const std::string& scenario_label,
                                     const CalibrationSettings& s);

}  // namespace jezero::verify
