// jezero eval BUNDLE: flies the bundle's three agents (switching by altitude,
// camera only) beside the baseline controller on the same initial states,
// and prints and writes the figures the bundle's manifest records.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "nn/bundle.hpp"
#include "sim/scenario.hpp"
#include "trainer/evaluate.hpp"

namespace jezero::app {

void register_eval(CLI::App& app) {
  struct Options {
    std::string bundle;
    std::string scenario = "configs/jezero.toml";
    int episodes = 300;
    std::uint64_t seed = 1000000;
    std::string out = "out/eval";
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("eval", "fly a model bundle's agents beside the baseline");
  cmd->add_option("bundle", o->bundle, "model bundle folder")->required();
  cmd->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "first seed (episode i uses seed + i)")->capture_default_str();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->callback([o] {
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    const nn::Bundle b = nn::read_bundle(o->bundle);
    const auto r = trainer::evaluate_bundle(b, o->bundle, sc, o->seed, o->episodes, o->out);
    spdlog::info(
        "success rate {:.2f}% over {} episodes from seed {} (baseline {:.2f}%); touchdown "
        "error p95 {:.2f} m, speed p95 {:.2f} m/s; wrote {}/summary.json",
        100 * r.figures.at("success_rate"), o->episodes, o->seed,
        100 * r.figures.at("baseline_success_rate"), r.figures.at("touchdown_error_m_p95"),
        r.figures.at("touchdown_speed_mps_p95"), o->out);
  });
}

}  // namespace jezero::app
