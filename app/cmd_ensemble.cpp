// jezero ensemble BASE --add K:BUNDLE ... --out DIR: a bundle whose agent K
// flies the mean action of the base's network and other draws of it
// (trainer/ensemble.hpp), evaluated like a trained bundle and with the
// evaluation in its manifest.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "common/input_error.hpp"
#include "sim/scenario.hpp"
#include "trainer/ensemble.hpp"
#include "trainer/evaluate.hpp"

namespace jezero::app {

void register_ensemble(CLI::App& app) {
  struct Options {
    std::string base;
    std::vector<std::string> add;
    std::string out;
    std::string scenario = "configs/jezero.toml";
    int episodes = 300;
    std::uint64_t seed = 1000000;
    std::string eval_out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "ensemble", "fly an agent as the mean of several draws of it: add other bundles' networks");
  cmd->add_option("base", o->base, "bundle whose agents, detectors and backgrounds are kept")
      ->required();
  cmd->add_option("--add", o->add, "K:BUNDLE: that bundle's agent K joins agent K's ensemble")
      ->required();
  cmd->add_option("--out", o->out, "folder of the new bundle (must not hold one)")->required();
  cmd->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "evaluation episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "first evaluation seed")->capture_default_str();
  cmd->add_option("--eval-out", o->eval_out, "evaluation outputs (default: OUT-eval)");
  cmd->callback([o] {
    namespace fs = std::filesystem;
    const fs::path out = o->out;
    if (fs::exists(out / nn::kManifestFile))
      throw InputError(out.string(), "", "already holds a bundle: choose another --out");
    std::vector<trainer::EnsembleDraw> draws;
    for (const std::string& a : o->add) draws.push_back(trainer::parse_ensemble_draw(a, "--add"));
    nn::Bundle b = trainer::assemble_ensemble(o->base, draws);
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    const fs::path eval_out =
        o->eval_out.empty() ? fs::path(o->out + "-eval") : fs::path(o->eval_out);
    const auto r = trainer::evaluate_bundle(b, o->base, sc, o->seed, o->episodes, eval_out);
    // The flight figures are the ensemble's now; the detector's stay the base's.
    for (const auto& [key, value] : r.figures) b.training.evaluation[key] = value;
    std::string command = "jezero ensemble " + o->base;
    for (const std::string& a : o->add) command += " --add " + a;
    command += fmt::format(" --out {} --scenario {} --episodes {} --seed {}", o->out, o->scenario,
                           o->episodes, o->seed);
    b.training.command = command + " (base trained by: " + b.training.command + ")";
    nn::write_bundle(out, b);
    std::string sizes;
    for (const nn::AgentModel& a : b.agents)
      sizes += fmt::format("{}agent {}: {}", sizes.empty() ? "" : ", ", a.index, a.networks());
    spdlog::info(
        "wrote {} (networks per agent: {}); success rate {:.2f}% over {} episodes from seed {} "
        "(baseline {:.2f}%); evaluation in {}",
        out.string(), sizes, 100 * r.figures.at("success_rate"), o->episodes, o->seed,
        100 * r.figures.at("baseline_success_rate"), eval_out.string());
  });
}

}  // namespace jezero::app
