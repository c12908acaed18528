// jezero probe-estimator: trains a fresh extractor for one band on
// demonstration flights and scores it, per altitude, on flights it never saw
// beside the "over the target" prior (trainer/estimator_probe.hpp). The
// quick test of a scenario change before a full training.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/commands.hpp"
#include "common/atomic_file.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/estimator_probe.hpp"

namespace jezero::app {

void register_probe(CLI::App& app) {
  struct Options {
    std::string scenario = "configs/jezero.toml";
    std::string out = "out/probe";
    trainer::ProbeOptions probe;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "probe-estimator", "how well a band's extractor locates the lander on unseen flights");
  cmd->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--band", o->probe.band, "agent band")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  cmd->add_option("--flights", o->probe.train_flights, "demonstration flights to train on")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--held-out", o->probe.held_out_flights, "flights to score on")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--epochs", o->probe.epochs, "estimator epochs")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--bins", o->probe.bins, "altitude bins across the band")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--random-pairs", o->probe.random_pairs,
                  "random-state pairs to train on beside the flights (-1: the scenario's)")
      ->check(CLI::Range(-1, 10000000))
      ->capture_default_str();
  cmd->add_option("--held-out-pairs", o->probe.held_out_pairs, "random-state pairs to score on")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->probe.seed, "training flights' seed (held out: seed + 98)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder (probe.json, probe.md)")->capture_default_str();
  cmd->callback([o] {
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
    sim::LandingEnv env(sc, terrain);
    const trainer::ProbeReport r = trainer::probe_estimator(env, o->probe);
    nlohmann::json j = trainer::probe_json(r);
    j["scenario"] = o->scenario;
    j["scenario_sha256"] = sc.sha256;
    const std::filesystem::path out = o->out;
    std::filesystem::create_directories(out);
    write_file_atomic(out / "probe.json", j.dump(2) + "\n");
    const std::string md = trainer::probe_markdown(r);
    write_file_atomic(out / "probe.md", md);
    fmt::print("{}", md);
    spdlog::info("wrote {}/probe.json and probe.md", o->out);
  });
}

}  // namespace jezero::app
