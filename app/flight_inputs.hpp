#pragma once
// Activation inputs from simulated flights for `jezero wcet` and `jezero
// bench infer`: the flights of verify::fly_frames (the procedure the code
// generator calibrates with): per initial state, the bundle's float agents
// clean, the agents under FGSM (eps cycling over {1, 5, 10, 15, 20}/255,
// the scenario's [detector] eps_255), and the baseline controller with every
// step also FGSM-attacked. Frame pairs are taken evenly over each agent's
// altitude band, clean and attacked.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "nn/bundle.hpp"
#include "target/host/inputs_file.hpp"
#include "verify/sim_calibration.hpp"

namespace jezero::app {

struct FlightInputOptions {
  std::string scenario = "configs/jezero.toml";
  int episodes = 4;           // initial states (each flown three ways)
  int per_agent = 100;        // clean frame pairs per agent (as many attacked are added)
  std::uint64_t seed = 8000;  // first initial state (verify::flight_frame_seed); also the order
};
void add_flight_input_options(CLI::App& cmd, FlightInputOptions& o);

struct FlightInputs {
  std::vector<wcet::InputRecord> clean;        // per agent in band order
  std::vector<wcet::InputRecord> records;      // clean + attacked, in a seeded random order
  std::vector<wcet::InputRecord> mcu_records;  // per agent: one clean, one FGSM at the largest eps
  std::string note;
  // Every pair flown, and what flew them (verify::describe): the code
  // generator calibrates on them (verify::calibration_from).
  std::vector<verify::FlightFrame> flown;
  std::string flown_source;
};
// `b` as read from `bundle_dir` (named in errors).
FlightInputs flight_inputs(const FlightInputOptions& o, const nn::Bundle& b,
                           const std::string& bundle_dir);

}  // namespace jezero::app
