// jezero verify BUNDLE: the closed loop, float networks against the
// generated fixed-point code (docs/verify.md). Under `mpirun -n K` the
// flights are split across the ranks; the report is the same as with one.
// Exits nonzero, naming the criteria, when a pass criterion fails.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "verify/mpi_world.hpp"
#include "verify/verify.hpp"

namespace jezero::app {

namespace {

void add_campaign_options(CLI::App* cmd, verify::CampaignPlan& plan, std::string& attack) {
  cmd->add_option("--episodes", plan.episodes, "clean initial states, each flown by both pilots")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--attacked-episodes", plan.attacked_episodes,
                  "the first initial states again under attack, both pilots")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", plan.first_seed, "first seed (episode i uses seed + i; < 2^63)")
      ->capture_default_str();
  cmd->add_option("--attack", attack, "attack on the frames: fgsm, sign-noise or none")
      ->capture_default_str();
  cmd->add_option("--detector-every", plan.detector_every,
                  "compare the detectors on every k-th step (DeepSHAP is most of a step's cost)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--eps", plan.eps_255, "attack strengths in 1/255 (default: scenario eps_255)")
      ->delimiter(',');
}

}  // namespace

void register_verify(CLI::App& app) {
  struct Options {
    verify::VerifyOptions v;
    std::string attack = "fgsm";
    bool no_resume = false;
    double min_agreement = 0.995;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "closed loop: the bundle's float networks against its generated fixed-point code");
  cmd->add_option("bundle", o->v.bundle, "model bundle folder")->required();
  cmd->add_option("--scenario", o->v.scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--out", o->v.out, "report folder")->capture_default_str();
  cmd->add_option("--cache", o->v.cache, "flight libraries, by bundle sha256")
      ->capture_default_str();
  cmd->add_flag("--rebuild", o->v.rebuild, "generate and compile again, ignoring the cache");
  cmd->add_flag("--no-resume", o->no_resume, "fly every flight again");
  add_campaign_options(cmd, o->v.plan, o->attack);
  cmd->add_option("--min-detector-agreement", o->min_agreement,
                  "pass criterion: fraction of steps the two detectors agree on")
      ->check(CLI::Range(0.0, 2.0))
      ->capture_default_str();
  cmd->add_option("--calibration-episodes", o->v.calibration.episodes,
                  "initial states the code generator calibrates on (agents, FGSM, baseline)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--calibration-frames", o->v.calibration.frames, "clean calibration frame pairs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--compiler", o->v.compile.compiler, "host C++ compiler for the flight code");
  cmd->add_option("--jobs", o->v.compile.jobs, "compiler processes")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([o] {
    o->v.plan.attack = verify::attack_kind_from_string(o->attack);
    o->v.resume = !o->no_resume;
    o->v.detector_agreement_min = o->min_agreement;
    const verify::MpiWorld world;  // MPI only when mpirun started us
    const verify::VerifyOutcome r = verify::run_verify(o->v, world);
    if (!world.broadcast(r.passed ? 1 : 0)) {
      std::string f;
      for (const auto& x : r.failures) f += (f.empty() ? "" : ", ") + x;
      if (world.root())
        throw std::runtime_error(
            fmt::format("verification FAILED: {} (see {})", f, r.report_md.string()));
      throw std::runtime_error("verification FAILED (report on rank 0)");
    }
    if (world.root()) spdlog::info("verification passed: {}", r.report_md.string());
  });
}

}  // namespace jezero::app
