// jezero pipeline BUNDLE --out DIR: code generation, a build of the
// generated code, the closed-loop verification and the WCET report, linked
// by one index (DIR/index.md, DIR/index.json). Exits nonzero when a step fails.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "verify/pipeline.hpp"

namespace jezero::app {

void register_pipeline(CLI::App& app) {
  struct Options {
    verify::PipelineOptions p;
    std::string attack = "sign-noise";
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "pipeline", "codegen, build, verify and WCET of a bundle, with one index report");
  cmd->add_option("bundle", o->p.bundle, "model bundle folder")->required();
  cmd->add_option("--out", o->p.out, "output folder")->required();
  cmd->add_option("--scenario", o->p.scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--episodes", o->p.plan.episodes, "clean initial states, both pilots")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--attacked-episodes", o->p.plan.attacked_episodes,
                  "the first initial states again under attack, both pilots")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->p.plan.first_seed, "first seed (< 2^63)")->capture_default_str();
  cmd->add_option("--attack", o->attack, "sign-noise (FGSM stand-in) or none")
      ->capture_default_str();
  cmd->add_option("--calibration-episodes", o->p.calibration.episodes,
                  "baseline episodes the code generator calibrates on")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--calibration-frames", o->p.calibration.frames, "clean calibration frame pairs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->callback([o] {
    o->p.plan.attack = verify::attack_kind_from_string(o->attack);
    const verify::PipelineOutcome r = verify::run_pipeline(o->p);
    if (!r.passed)
      throw std::runtime_error(fmt::format("pipeline FAILED (see {})", r.index_md.string()));
  });
}

}  // namespace jezero::app
