// jezero wcet BUNDLE --out DIR: generates the bundle's flight code, builds
// the WCET harness for it, runs the two-core executive pinned (warm, cold,
// alone, with a stress-ng co-runner, both rate groups at once) and on the
// Cortex-M4 / M7 under QEMU -icount, and writes report.md, report.json and
// report.png (docs/wcet.md). The activation inputs are frames from baseline
// flights of the scenario (every agent's band), clean and perturbed.
#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "app/flight_inputs.hpp"
#include "codegen/codegen.hpp"
#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "sim/scenario.hpp"
#include "target/host/run.hpp"

namespace jezero::app {
namespace {

struct WcetCmdOptions {
  std::string bundle;
  std::string out;
  std::string generated;  // existing codegen output (skips generation)
  FlightInputOptions inputs;
  int codegen_frames = 200;
  int repeat = 4;
  int block = 50;
  double p_exceed = 1e-9;
  bool no_corunner = false, no_pair = false, no_realtime = false;
  std::vector<std::string> mcu = {"cortex-m4", "cortex-m7"};
  int pair_period_us = 0;
};

void run_wcet_cmd(const WcetCmdOptions& o) {
  namespace fs = std::filesystem;
  const nn::Bundle b = nn::read_bundle(o.bundle);
  const sim::Scenario scenario = sim::load_scenario(o.inputs.scenario);
  const FlightInputs fi = flight_inputs(o.inputs, b, o.bundle);

  fs::path gen = o.generated;
  if (gen.empty()) {
    gen = fs::absolute(fs::path(o.out) / "generated");
    // The calibration `jezero codegen` uses, on the flights the inputs come from.
    const codegen::Calibration cal =
        verify::calibration_from(fi.flown, b, o.codegen_frames, fi.flown_source);
    spdlog::info("generating the flight code into {}", gen.string());
    codegen::write_generated(codegen::generate(fs::path(o.bundle), cal.frames, cal.note), gen);
  }

  wcet::WcetOptions w;
  w.root = fs::absolute(JEZERO_SOURCE_DIR);
  w.generated_dir = fs::absolute(gen);
  w.out_dir = fs::absolute(o.out);
  w.inputs = fi.records;
  w.mcu_inputs = fi.mcu_records;
  w.inputs_note = fi.note;
  w.bundle = o.bundle;
  w.repeat = o.repeat;
  w.block = o.block;
  w.p_exceed = o.p_exceed;
  w.deadline_us = scenario.lander.control_period_s * 1e6;
  w.realtime = !o.no_realtime;
  w.corunner = !o.no_corunner;
  w.pair = !o.no_pair;
  w.pair_period_us = o.pair_period_us;
  w.mcu.clear();
  for (const auto& m : o.mcu) {
    if (m != "cortex-m4" && m != "cortex-m7")
      throw InputError("--mcu", "", "expected cortex-m4 or cortex-m7, got '" + m + "'");
    w.mcu.push_back({m, m});
  }
  const nlohmann::json r = wcet::run_wcet(w);
  for (const auto& t : r["host"]["tasks"])
    spdlog::info(
        "{} ({}): max {:.1f} us, p99.9 {:.1f} us, pWCET {:.1f} us at {:g}/activation, margin "
        "{:.0f} us",
        t["task"].get<std::string>(), t["condition"].get<std::string>(),
        t["summary_us"]["max"].get<double>(), t["p999_us"].get<double>(),
        t["pwcet_us"].get<double>(), o.p_exceed, t["margin_us"].get<double>());
  spdlog::info("wrote {}/report.md, report.json, report.png", o.out);
}

}  // namespace

void register_wcet(CLI::App& app) {
  auto o = std::make_shared<WcetCmdOptions>();
  CLI::App* cmd = app.add_subcommand(
      "wcet", "execution times of the two flight tasks, measured and probabilistic");
  cmd->add_option("bundle", o->bundle, "model bundle folder")->required();
  cmd->add_option("--out", o->out, "report folder")->required();
  cmd->add_option("--generated", o->generated, "use this codegen output instead of generating");
  add_flight_input_options(*cmd, o->inputs);
  cmd->add_option("--codegen-frames", o->codegen_frames,
                  "clean calibration frame pairs for codegen")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "passes over the inputs per condition")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--block", o->block, "activations per block maximum (extreme-value fit)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--p-exceed", o->p_exceed, "exceedance probability per activation")
      ->check(CLI::Range(1e-15, 0.1))
      ->capture_default_str();
  cmd->add_option("--mcu", o->mcu,
                  "Cortex-M images to build and count (cortex-m4, cortex-m7; none: --mcu '')")
      ->capture_default_str();
  cmd->add_option("--pair-period-us", o->pair_period_us,
                  "period of the both-rate-groups run (0: twice the longest single-task "
                  "activation, at most the deadline)")
      ->check(CLI::Range(0, 0) | CLI::Range(100, 1000000))
      ->capture_default_str();
  cmd->add_flag("--no-corunner", o->no_corunner, "skip the stress-ng conditions");
  cmd->add_flag("--no-pair", o->no_pair, "skip the both-rate-groups run");
  cmd->add_flag("--no-realtime", o->no_realtime, "do not ask for SCHED_FIFO and mlockall");
  cmd->callback([o] {
    o->mcu.erase(std::remove(o->mcu.begin(), o->mcu.end(), std::string()), o->mcu.end());
    run_wcet_cmd(*o);
  });
}

}  // namespace jezero::app
