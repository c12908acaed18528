#pragma once
// Activation inputs from simulated flights for `jezero wcet` and `jezero
// bench infer`: the baseline controller flies descents of the scenario and
// frame pairs are taken evenly over each agent's altitude band, clean and
// perturbed. The perturbation is random sign noise of eps in
// {1, 5, 10, 15, 20}/255 on both frames: a stand-in for FGSM until the
// attack issue (#5) lands.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "nn/bundle.hpp"
#include "target/host/inputs_file.hpp"

namespace jezero::app {

struct FlightInputOptions {
  std::string scenario = "configs/jezero.toml";
  int episodes = 4;           // baseline descents
  int per_agent = 100;        // clean frame pairs per agent
  std::uint64_t seed = 8000;  // first episode; also the noise and the order
};
void add_flight_input_options(CLI::App& cmd, FlightInputOptions& o);

struct FlightInputs {
  std::vector<wcet::InputRecord> clean;        // per agent in band order
  std::vector<wcet::InputRecord> records;      // clean + perturbed, in a seeded random order
  std::vector<wcet::InputRecord> mcu_records;  // per agent: one clean, one eps 20/255
  std::string note;
};
FlightInputs flight_inputs(const FlightInputOptions& o, const nn::Bundle& b);

}  // namespace jezero::app
