#pragma once
// A verification campaign: the planned flights (every seed flown by both
// pilots, clean and attacked), split across MPI ranks by a fixed rule (run
// i on rank i mod K) and gathered on rank 0 in plan order, so K ranks give
// the same results as one. Each finished flight is also written to a resume
// folder: a stopped campaign restarted with the same plan flies only the rest.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "verify/attack.hpp"
#include "verify/closed_loop.hpp"
#include "verify/mpi_world.hpp"

namespace jezero::verify {

struct CampaignPlan {
  std::uint64_t first_seed = 2000000;  // below 2^63: never a training seed
  int episodes = 20;                   // clean initial states, each flown by both pilots
  int attacked_episodes = 20;          // the first ones again, attacked, both pilots
  AttackKind attack = AttackKind::kFgsm;
  std::vector<double> eps_255;  // attacked episode j uses eps_255[j mod size]
  int detector_every = 1;       // both detectors on steps 0, k, 2k, ... (LoopSettings)

  nlohmann::json to_json() const;
};

struct PlannedRun {
  std::int64_t index = 0;
  std::uint64_t seed = 0;
  Pilot pilot = Pilot::kFloat;
  Attack attack;
};

// Throws std::invalid_argument on seeds at or above 2^63 (training seeds)
// or an attacked plan without strengths.
std::vector<PlannedRun> plan_runs(const CampaignPlan& p);

// Flies this rank's share (resuming from `resume_dir` when not empty) and
// returns every run's result on rank 0, in plan order; empty elsewhere.
// A failure on any rank is rethrown on rank 0 with the rank named.
std::vector<EpisodeResult> run_campaign(const std::vector<PlannedRun>& runs, ClosedLoop& loop,
                                        const MpiWorld& world,
                                        const std::filesystem::path& resume_dir);

}  // namespace jezero::verify
