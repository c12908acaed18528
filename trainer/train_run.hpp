#pragma once
// `jezero train`: the three agents trained in the paper's order, evaluated
// together with switching by altitude, and shipped as a model bundle.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::trainer {

struct TrainOptions {
  std::filesystem::path out;    // runs/NAME
  bool resume = false;          // continue a killed run from its checkpoints
  std::string preset;           // "" (the scenario's), "fast" or "paper"
  double budget_scale = 1.0;    // multiplies env steps and episodes (smoke tests: tiny)
  std::uint64_t eval_seed = 0;  // first evaluation seed (episode i uses eval_seed + i)
  std::string command_line;     // recorded in the bundle's manifest
  // The agents outside retrain_from .. retrain_to taken from this bundle
  // instead of trained (empty: all three trained); each flies its selection
  // flights to hand over to the next. Adopting an agent below a retrained
  // one measures a change to one band with the bands after it held fixed.
  std::filesystem::path agents_from;
  int retrain_from = 1;
  int retrain_to = 3;
};

// Returns the evaluation summary (also written to out/eval/summary.json).
nlohmann::json train(const sim::Scenario& scenario, std::shared_ptr<const sim::Terrain> terrain,
                     const TrainOptions& options);

}  // namespace jezero::trainer
