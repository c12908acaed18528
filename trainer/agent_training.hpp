#pragma once
// Training one agent of the three (paper Sec. 4.1), stage by stage, each
// stage checkpointed so that a killed run resumes where it stopped:
//   1. pretrain its extractor as a state estimator on the demonstrations;
//   2. SAC on the frozen features, replay seeded with the demonstrations,
//      episodes starting from the states handed over by agent k - 1;
//   3. fly it to collect the states it hands over to agent k + 1.
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "nn/arch.hpp"
#include "nn/networks.hpp"
#include "sim/landing_env.hpp"
#include "trainer/demonstrations.hpp"
#include "trainer/learning_curve.hpp"
#include "trainer/run_layout.hpp"

namespace jezero::trainer {

struct AgentTrainingContext {
  const sim::Scenario& scenario;
  const sim::SacParams& sac;  // the preset in use
  nn::ArchSpec arch;
  RunLayout layout;
  double budget_scale = 1.0;   // multiplies env steps (smoke tests use tiny budgets)
  double wall_offset_s = 0.0;  // wall time of earlier sessions of this run
};

struct AgentResult {
  nn::Actor<float> actor;
  nlohmann::json report;                    // estimator and SAC figures
  std::vector<HandOver> next_start_states;  // for agent k + 1 (empty for agent 3)
  LearningCurve curve;                      // one row per SAC episode
};

// Trains agent k (1..3) from its band's demonstrations and start states.
// `later` is empty, or the fixed agents after k (later[j] flies band
// k + 1 + j): then its DAgger iterates and its SAC-or-cloned choice are
// judged by the landings those agents make from its hand-overs, not by
// hand-overs in view.
AgentResult train_agent(const AgentTrainingContext& ctx, sim::LandingEnv& env, int k,
                        const BandData& demos, const std::vector<HandOver>& start_states,
                        std::vector<nn::Actor<float>> later = {});

// Takes agent k as trained elsewhere (a bundle's actor) instead of training
// it: flies it from the start states its selection would fly, reports the
// outcomes (`selection.adopted`) and `source`, and checkpoints it as trained,
// its hand-overs as agent k + 1's start states. A resume then loads it as
// any trained agent. With `ensemble`, the adopted agent flies the mean
// action of `actor` and those draws, as the bundle it came from flies it.
AgentResult adopt_agent(const AgentTrainingContext& ctx, sim::LandingEnv& env, int k,
                        const nn::Actor<float>& actor, const std::vector<HandOver>& start_states,
                        const nlohmann::json& source, std::vector<nn::Actor<float>> ensemble = {});

void save_handovers(const std::filesystem::path& path, const std::vector<HandOver>& h);
std::vector<HandOver> load_handovers(const std::filesystem::path& path);
void save_actor(const std::filesystem::path& path, nn::Actor<float>& a);
void load_actor(const std::filesystem::path& path, nn::Actor<float>& a);

}  // namespace jezero::trainer
