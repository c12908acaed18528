// jezero experiment table5|table6 BUNDLE: the paper's Tables 5 and 6 beside
// ours, printed as Markdown and written as Markdown and JSON
// (docs/attacks-and-detector.md).
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "common/atomic_file.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/experiment_table5.hpp"
#include "trainer/experiment_table6.hpp"

namespace jezero::app {

namespace {

void emit(const std::filesystem::path& out, const std::string& name, const nlohmann::json& j,
          const std::string& md) {
  std::filesystem::create_directories(out);
  write_file_atomic(out / (name + ".json"), j.dump(2) + "\n");
  write_file_atomic(out / (name + ".md"), md);
  std::cout << md << std::flush;
  spdlog::info("wrote {} and {}", (out / (name + ".md")).string(),
               (out / (name + ".json")).string());
}

}  // namespace

void register_experiment(CLI::App& app) {
  struct Options {
    std::string bundle;
    std::string scenario = "configs/jezero.toml";
    std::string data;
    std::string out = "out/experiments";
    int episodes = 0;
    std::uint64_t seed = 3000000;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("experiment", "the paper's tables, beside ours");
  cmd->require_subcommand(1);

  CLI::App* t5 = cmd->add_subcommand("table5", "detector accuracy on the SHAP data set");
  t5->add_option("bundle", o->bundle, "model bundle folder")->required();
  t5->add_option("--data", o->data, "data set folder of jezero train-detector")->required();
  t5->add_option("--out", o->out, "output folder")->capture_default_str();
  t5->callback([o] {
    const auto r = trainer::experiment_table5(o->bundle, o->data);
    emit(o->out, "table5", r, trainer::table5_markdown(r));
  });

  CLI::App* t6 = cmd->add_subcommand("table6", "agents and detector in the loop under attack");
  t6->add_option("bundle", o->bundle, "model bundle folder")->required();
  t6->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  t6->add_option("--episodes", o->episodes,
                 "episodes per eps (default: [detector] experiment_episodes)")
      ->check(CLI::Range(1, 1000000));
  t6->add_option("--seed", o->seed, "first seed (episode i uses seed + i)")->capture_default_str();
  t6->add_option("--out", o->out, "output folder")->capture_default_str();
  t6->callback([o] {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
    // Batch-1 attacks and SHAP: a second OpenMP thread only spins (measured:
    // 37 % of the time in libgomp on the shared machine).
    Eigen::setNbThreads(1);
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
    trainer::Table6Options t;
    t.bundle_dir = o->bundle;
    t.episodes = o->episodes > 0 ? o->episodes : sc.detector.experiment_episodes;
    t.first_seed = o->seed;
    const auto r = trainer::experiment_table6(sc, terrain, t);
    emit(o->out, "table6", r, trainer::table6_markdown(r));
  });
}

}  // namespace jezero::app
