// jezero pipeline BUNDLE --out DIR: code generation, a build of the
// generated code, the closed-loop verification and the WCET report, linked
// by one index (DIR/index.md, DIR/index.json). Exits nonzero when a step fails.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "app/flight_inputs.hpp"
#include "nn/bundle.hpp"
#include "sim/scenario.hpp"
#include "target/host/run.hpp"
#include "verify/pipeline.hpp"

namespace jezero::app {
namespace {

// The WCET step: `jezero wcet` with its default inputs, on the pipeline's
// generated code; one pass over the inputs per condition (the pipeline's
// time budget). Fails when a task's pWCET leaves no margin to the deadline.
std::string wcet_step(const verify::PipelineOptions& p, const std::filesystem::path& generated,
                      const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  const nn::Bundle b = nn::read_bundle(p.bundle);
  const sim::Scenario sc = sim::load_scenario(p.scenario);
  FlightInputOptions in;
  in.scenario = p.scenario.string();
  const FlightInputs fi = flight_inputs(in, b, p.bundle.string());
  wcet::WcetOptions w;
  w.root = fs::absolute(JEZERO_SOURCE_DIR);
  w.generated_dir = fs::absolute(generated);
  w.out_dir = fs::absolute(out);
  w.inputs = fi.records;
  w.mcu_inputs = fi.mcu_records;
  w.inputs_note = fi.note;
  w.bundle = p.bundle.string();
  w.repeat = 1;
  w.deadline_us = sc.lander.control_period_s * 1e6;
  const nlohmann::json r = wcet::run_wcet(w);
  std::string note;
  double worst_margin_us = std::numeric_limits<double>::infinity();
  for (const auto& t : r.at("host").at("tasks")) {
    worst_margin_us = std::min(worst_margin_us, t.at("margin_us").get<double>());
    note += fmt::format("{}{} ({}): pWCET {:.0f} us", note.empty() ? "" : "; ",
                        t.at("task").get<std::string>(), t.at("condition").get<std::string>(),
                        t.at("pwcet_us").get<double>());
  }
  if (worst_margin_us < 0)
    throw std::runtime_error(
        fmt::format("a task misses the {:.0f} us deadline: {}", w.deadline_us, note));
  return fmt::format("deadline {:.0f} us, smallest margin {:.0f} us; {}", w.deadline_us,
                     worst_margin_us, note);
}

}  // namespace

void register_pipeline(CLI::App& app) {
  struct Options {
    verify::PipelineOptions p;
    std::string attack = "fgsm";
    bool no_wcet = false;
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
  cmd->add_option("--detector-every", o->p.plan.detector_every,
                  "compare the detectors on every k-th step")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--attack", o->attack, "attack on the frames: fgsm, sign-noise or none")
      ->capture_default_str();
  cmd->add_option("--calibration-episodes", o->p.calibration.episodes,
                  "initial states the code generator calibrates on (agents, FGSM, baseline)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--calibration-frames", o->p.calibration.frames, "clean calibration frame pairs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("--no-wcet", o->no_wcet, "skip the WCET step (reported 'not run')");
  cmd->callback([o] {
    if (!o->no_wcet)
      o->p.wcet = [o](const std::filesystem::path& gen, const std::filesystem::path& out) {
        return wcet_step(o->p, gen, out);
      };
    o->p.plan.attack = verify::attack_kind_from_string(o->attack);
    const verify::PipelineOutcome r = verify::run_pipeline(o->p);
    if (!r.passed)
      throw std::runtime_error(fmt::format("pipeline FAILED (see {})", r.index_md.string()));
  });
}

}  // namespace jezero::app
