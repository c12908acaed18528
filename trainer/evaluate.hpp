#pragma once
// Evaluation of the trained agents as they fly (paper Fig. 6): all three,
// switching by altitude, from the camera alone, beside the true-state
// baseline controller and the minimum-fuel trajectory (sim/fuel_optimal.hpp)
// from the same initial states.
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/bundle.hpp"
#include "nn/networks.hpp"
#include "sim/landing_env.hpp"

namespace jezero::trainer {

struct EvaluationResult {
  nlohmann::json summary;                 // agents and baseline, as summarize_flights
  std::map<std::string, double> figures;  // the headline numbers for the manifest
  // Per agent (index agent - 1), F x N: that agent's features seen in flight (DeepSHAP).
  std::vector<nn::Mat<double>> background_features;
};

// Flies episodes first_seed .. first_seed + episodes - 1; writes summary.json,
// fig9_agents.png, fig9_baseline.png and the step logs of the agents' first
// 20 failed flights (failed/episode_SEED.csv) into out_dir. ensembles[k-1]
// (empty, or one list per agent) fly beside actors[k-1] (VisionPolicy).
EvaluationResult evaluate_agents(const sim::Scenario& sc, sim::LandingEnv& env,
                                 const std::vector<nn::Actor<float>>& actors,
                                 std::uint64_t first_seed, int episodes,
                                 const std::filesystem::path& out_dir,
                                 const std::vector<std::vector<nn::Actor<float>>>& ensembles = {});

// evaluate_agents on a bundle's agents (ensembles flown as their mean), in
// an environment of its own: warns when the bundle was trained on another
// scenario, and refuses other frame gaps (check_frame_gaps) or other than 3
// agents, naming `bundle`.
EvaluationResult evaluate_bundle(const nn::Bundle& b, const std::string& bundle,
                                 const sim::Scenario& sc, std::uint64_t first_seed, int episodes,
                                 const std::filesystem::path& out_dir);

}  // namespace jezero::trainer
