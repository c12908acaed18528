// jezero train-detector BUNDLE --data DIR: the attack detector's stage
// (docs/attacks-and-detector.md): the SHAP data set of FGSM-attacked flights
// (resumable, checkpointed in chunks of flights), then the LSTM detector
// (shared, per agent and raw-feature baseline measured), exported into the
// bundle, which is rewritten atomically.
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/detector_training.hpp"
#include "trainer/shap_dataset.hpp"

namespace jezero::app {

void register_train_detector(CLI::App& app) {
  struct Options {
    std::string bundle;
    std::string scenario = "configs/jezero.toml";
    std::string data;
    std::string stage = "all";
    int benign_samples = 0;
    int after_attack_samples = 0;
    std::string detectors = "auto";
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("train-detector",
                         "make the SHAP data set of attacked flights, train the attack detector, "
                         "export it into the bundle");
  cmd->add_option("bundle", o->bundle, "model bundle folder (its detector is replaced)")
      ->required();
  cmd->add_option("--scenario", o->scenario, "scenario TOML file ([detector])")
      ->capture_default_str();
  cmd->add_option("--data", o->data,
                  "data set folder (chunks, dataset.bin, reports); "
                  "rerunning resumes from its chunks")
      ->required();
  cmd->add_option("--stage", o->stage, "data, detector or all")
      ->check(CLI::IsMember({"data", "detector", "all"}))
      ->capture_default_str();
  cmd->add_option("--benign-samples", o->benign_samples,
                  "extra clean frames seen through benign perturbations (Gaussian noise, "
                  "brightness), as negatives; 0: the paper's data set")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--after-attack-samples", o->after_attack_samples,
                  "extra clean frames from after each attack (the attacked flight flown out "
                  "with a clean camera, frames drawn from all of it after the window), as "
                  "negatives; 0: none")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--detectors", o->detectors,
                  "what the bundle gets: auto (one per agent when they validate better, else one "
                  "for all), shared or per-agent")
      ->check(CLI::IsMember({"auto", "shared", "per-agent"}))
      ->capture_default_str();
  cmd->callback([o] {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
    // Batch-1 attacks and SHAP: a second OpenMP thread only spins (measured:
    // 37 % of the time in libgomp on the shared machine).
    Eigen::setNbThreads(1);
    const sim::Scenario sc = sim::load_scenario(o->scenario);
    const std::string command =
        "jezero train-detector " + o->bundle + " --scenario " + o->scenario + " --data " + o->data +
        " --stage " + o->stage +
        (o->benign_samples > 0 ? " --benign-samples " + std::to_string(o->benign_samples) : "") +
        (o->after_attack_samples > 0
             ? " --after-attack-samples " + std::to_string(o->after_attack_samples)
             : "") +
        (o->detectors != "auto" ? " --detectors " + o->detectors : "");
    if (o->stage != "detector") {
      auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
      trainer::ShapDatasetOptions d;
      d.bundle_dir = o->bundle;
      d.out_dir = o->data;
      d.command_line = command;
      d.benign_samples = o->benign_samples;
      d.after_attack_samples = o->after_attack_samples;
      trainer::make_shap_dataset(sc, terrain, d);
    }
    if (o->stage != "data")
      trainer::train_detectors(sc, o->data, o->bundle, command,
                               trainer::detector_export_from(o->detectors));
  });
}

}  // namespace jezero::app
