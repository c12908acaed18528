// jezero train: the three vision SAC agents, trained in the paper's order and
// shipped as a model bundle (docs/training.md).
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/train_run.hpp"

namespace jezero::app {

void register_train(CLI::App& app) {
  struct Options {
    std::string scenario = "configs/jezero.toml";
    std::string out;
    bool resume = false;
    std::string preset;
    double scale = 1.0;
    std::uint64_t eval_seed = 1000000;
    std::string agents_from;
    int retrain_from = 3;
    int retrain_to = 3;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("train", "train the three landing agents, write a model bundle");
  cmd->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--out", o->out, "run folder (runs/NAME)")->required();
  cmd->add_flag("--resume", o->resume, "continue a stopped run from its checkpoints");
  cmd->add_option("--preset", o->preset, "fast or paper (default: the scenario's [train] preset)")
      ->check(CLI::IsMember({"fast", "paper"}));
  cmd->add_option("--budget-scale", o->scale, "multiply the step and episode budgets (smoke tests)")
      ->check(CLI::Range(1e-6, 100.0))
      ->capture_default_str();
  cmd->add_option("--eval-seed", o->eval_seed, "first evaluation seed")->capture_default_str();
  auto* from = cmd->add_option("--agents-from", o->agents_from,
                               "take the agents before --retrain-from from this bundle; they fly "
                               "their selection flights to hand over to the first one trained");
  cmd->add_option("--retrain-from", o->retrain_from,
                  "first agent trained with --agents-from (2: agents 2 and 3; 3: agent 3 only; "
                  "1 with --retrain-to 1 or 2)")
      ->check(CLI::Range(1, 3))
      ->needs(from)
      ->capture_default_str();
  cmd->add_option("--retrain-to", o->retrain_to,
                  "last agent trained with --agents-from; the agents after it are adopted too "
                  "(--retrain-from 2 --retrain-to 2: agent 2 only, on the bundle's agent 3)")
      ->check(CLI::Range(1, 3))
      ->needs(from)
      ->capture_default_str();
  cmd->callback([o] {
    // Fresh pages cost ~13 us per 4 KiB on this VM (docs/networks.md): keep
    // freed memory in the process instead of returning it to the kernel.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
    trainer::TrainOptions t;
    t.out = o->out;
    t.resume = o->resume;
    t.preset = o->preset;
    t.budget_scale = o->scale;
    t.eval_seed = o->eval_seed;
    t.agents_from = o->agents_from;
    t.retrain_from = o->retrain_from;
    t.retrain_to = o->retrain_to;
    t.command_line =
        "jezero train --scenario " + o->scenario + " --out " + o->out +
        (o->preset.empty() ? "" : " --preset " + o->preset) +
        (o->scale != 1.0 ? " --budget-scale " + std::to_string(o->scale) : "") +
        (o->agents_from.empty()
             ? ""
             : " --agents-from " + o->agents_from + " --retrain-from " +
                   std::to_string(o->retrain_from) +
                   (o->retrain_to != 3 ? " --retrain-to " + std::to_string(o->retrain_to) : ""));
    const auto summary = trainer::train(sc, terrain, t);
    spdlog::info("success rate {:.2f}% over {} episodes (baseline {:.2f}%)",
                 100 * summary["agents"]["success_rate"].get<double>(),
                 summary["episodes"].get<int>(),
                 100 * summary["baseline"]["success_rate"].get<double>());
  });
}

}  // namespace jezero::app
