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
#include <vector>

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
    int navigation_flights = 100;
    int confirm_alarms = 1;
    std::string distrust_on = "suspect";
    bool frames = false;
    std::uint64_t navigation_seed = 3500000;
    std::vector<int> recovery_bands{1, 2, 3};
    double recovery_false_alarms = 0.01;
    double vision_gain = -1.0;  // unset: the scenario's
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
  t6->add_option("--navigation-flights", o->navigation_flights,
                 "clean calibration flights of the recovery's navigation filter")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  t6->add_option("--navigation-seed", o->navigation_seed,
                 "first seed of those flights (keep it away from --seed's)")
      ->capture_default_str();
  t6->add_option("--confirm-alarms", o->confirm_alarms,
                 "consecutive suspect frames (or alarms, with --distrust-on alarm) before the "
                 "recovery executive distrusts the camera")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  t6->add_option("--distrust-on", o->distrust_on,
                 "what starts the recovery's distrust: each suspect frame (P above the "
                 "threshold), or only the executive's alarm (the bundle's alarm_k_of_n)")
      ->check(CLI::IsMember({"suspect", "alarm"}))
      ->capture_default_str();
  t6->add_option("--recovery-bands", o->recovery_bands,
                 "agent bands in which an alarm makes the executive distrust the camera")
      ->check(CLI::Range(1, 3))
      ->delimiter(',')
      ->capture_default_str();
  t6->add_option("--recovery-false-alarms", o->recovery_false_alarms,
                 "share of clean calibration frames the executive's alarm threshold lets through "
                 "(0: the detector's own threshold)")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  t6->add_option("--vision-gain", o->vision_gain,
                 "the recovery navigation filter's vision gain, over the scenario's [detector] "
                 "recovery_vision_gain (0: the gain whose dead-reckoned guidance command is "
                 "closest on the clean calibration flights)")
      ->check(CLI::Range(0.0, 1.0));
  t6->add_option("--out", o->out, "output folder")->capture_default_str();
  t6->add_flag("--frames", o->frames,
               "also write OUT/table6_frames.csv: every monitored frame's P(attack), its average "
               "and the executive's verdict, to judge an alarm rule offline on the same flights");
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
    t.navigation_flights = o->navigation_flights;
    t.navigation_seed = o->navigation_seed;
    t.confirm_alarms = o->confirm_alarms;
    t.distrust_on_alarm = o->distrust_on == "alarm";
    t.recovery_false_alarms = o->recovery_false_alarms;
    if (o->vision_gain >= 0.0) t.vision_gain = o->vision_gain;
    t.recovery_bands = 0;
    for (int band : o->recovery_bands) t.recovery_bands |= 1u << (band - 1);
    if (o->frames) t.frames_csv = std::filesystem::path(o->out) / "table6_frames.csv";
    const auto r = trainer::experiment_table6(sc, terrain, t);
    emit(o->out, "table6", r, trainer::table6_markdown(r));
  });
}

}  // namespace jezero::app
