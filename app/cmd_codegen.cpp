// jezero codegen BUNDLE --out DIR: fixed-point flight C++ for a model bundle
// (docs/codegen.md). The calibration frames come from the simulator (the
// bundle's agents and the baseline fly episodes, verify/sim_calibration.hpp;
// codegen/ itself may not use sim/) or,
// for outputs that must not move when the simulator changes (the golden
// files of tests/codegen), from codegen's deterministic synthetic frames.
#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <string>

#include "app/commands.hpp"
#include "codegen/codegen.hpp"
#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "sim/scenario.hpp"
#include "trainer/bundle_scenario.hpp"
#include "verify/sim_calibration.hpp"

namespace jezero::app {
namespace {

struct CodegenOptions {
  std::string bundle;
  std::string out = "generated";
  std::string calibration = "sim";
  std::string scenario = "configs/jezero.toml";
  int frames = 200;  // clean frame pairs; as many attacked ones are added
  int episodes = 10;
  std::uint64_t seed = 1000;
  int shap_frames = 64;
  bool check = false;  // compare with --out instead of writing it
};

void run_codegen(const CodegenOptions& o) {
  const nn::Bundle b = nn::read_bundle(o.bundle);
  codegen::Calibration cal;
  if (o.calibration == "sim") {
    // One calibration procedure for codegen, verify and pipeline, so the code
    // verify checks is the code codegen writes.
    verify::CalibrationSettings cs;
    cs.frames = o.frames;
    cs.episodes = o.episodes;
    cs.seed = o.seed;
    const sim::Scenario sc = sim::load_scenario(o.scenario);
    trainer::check_frame_gaps(b, o.bundle, sc);
    cal = verify::sim_calibration(sc, o.scenario, b, cs);
  } else if (o.calibration == "synthetic") {
    cal = codegen::synthetic_calibration(b.arch.image_px, o.frames, o.seed);
  } else {
    throw InputError("--calibration", "",
                     "expected 'sim' or 'synthetic', got '" + o.calibration + "'");
  }
  codegen::QuantiseOptions qo;
  qo.shap_frames = o.shap_frames;
  const auto start = std::chrono::steady_clock::now();
  const codegen::Generated g =
      codegen::generate(std::filesystem::path(o.bundle), cal.frames, cal.note, qo);
  spdlog::info("generation (quantise, emit, errors) took {:.1f} s",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (o.check) {
    const std::vector<std::string> diff = codegen::diff_generated(g, o.out);
    for (const auto& d : diff) spdlog::error("{}", d);
    if (!diff.empty())
      throw std::runtime_error(fmt::format(
          "{} differs from what {} generates ({} files); regenerate it with the same command "
          "without --check",
          o.out, o.bundle, diff.size()));
    spdlog::info("{} holds exactly the {} generated files", o.out, g.emitted.files.size());
    return;
  }
  codegen::write_generated(g, o.out);
  for (const auto& a : g.errors.agents)
    spdlog::info(
        "agent {}: max thrust error {:.3g} N (mean {:.3g}), max SHAP error {:.3g} of {:.3g}",
        a.index, a.thrust_max_n, a.thrust_mean_n, a.shap_max, a.shap_scale);
  for (const std::string& over : codegen::over_bounds(g.errors))
    spdlog::warn("over the report's bound: {}", over);
  spdlog::info("wrote {} files to {} (GNC arena {} B, monitor arena {} B)", g.emitted.files.size(),
               o.out, 2 * g.emitted.gnc.words, 2 * g.emitted.monitor.words);
}

}  // namespace

void register_codegen(CLI::App& app) {
  auto o = std::make_shared<CodegenOptions>();
  CLI::App* cmd = app.add_subcommand("codegen", "emit fixed-point flight C++ for a model bundle");
  cmd->add_option("bundle", o->bundle, "model bundle folder")->required();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--calibration", o->calibration, "calibration frames: sim or synthetic")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario, "scenario TOML file (sim calibration)")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "clean calibration frame pairs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes,
                  "initial states (sim calibration: agents clean, under FGSM, baseline)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "first calibration state (sim) or frame seed (synthetic)")
      ->capture_default_str();
  cmd->add_option("--shap-frames", o->shap_frames, "frames per agent that calibrate DeepSHAP")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("--check", o->check,
                "regenerate in memory and fail on any byte difference with --out (CI)");
  cmd->callback([o] { run_codegen(*o); });
}

}  // namespace jezero::app
