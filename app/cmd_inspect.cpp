// jezero inspect BUNDLE: what a model bundle holds (networks, shapes,
// parameter and MAC counts, file hashes), after the full validation of
// nn::read_bundle. --create-random SEED first writes a bundle of randomly
// initialised networks there (for the code generator before training exists).
#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "nn/bundle.hpp"
#include "nn/graph_stats.hpp"
#include "sim/scenario.hpp"
#include "trainer/arch_from_scenario.hpp"

namespace jezero::app {
namespace {

struct InspectOptions {
  std::string bundle;
  std::int64_t create_seed = -1;
  bool tiny = false;
  bool per_agent_detectors = false;
  bool detectors_read_change = false;
  std::vector<int> frame_gap_steps;
  std::string widths_of;  // a scenario whose [networks] the random bundle takes
};

std::string dims(const std::vector<std::int64_t>& s) {
  std::string o = "[";
  for (std::size_t i = 0; i < s.size(); ++i)
    o += (i ? "," : "") + (s[i] < 0 ? std::string("B") : std::to_string(s[i]));
  return o + "]";
}

std::string band(double v) {
  return std::isfinite(v) ? fmt::format("{:.0f} m", v) : (v > 0 ? "+inf" : "-inf");
}

void print_graph(const nn::Graph& g, const std::string& file) {
  const nn::GraphStats s = nn::graph_stats(g, file);
  fmt::print("    inputs: ");
  for (const auto& v : g.inputs) fmt::print("{} {}  ", v.name, dims(v.shape));
  fmt::print("\n    outputs: ");
  for (const auto& v : g.outputs) fmt::print("{} {}  ", v.name, dims(v.shape));
  fmt::print("\n    {} nodes:", g.nodes.size());
  for (const auto& [op, n] : s.op_counts) fmt::print(" {} x{}", op, n);
  fmt::print("\n    parameters {}, MACs per sample {}\n", s.params, s.macs);
}

void run_inspect(InspectOptions o) {
  if (o.create_seed >= 0) {
    nn::ArchSpec arch;
    if (!o.widths_of.empty()) {
      const sim::Scenario sc = sim::load_scenario(o.widths_of);
      arch = trainer::arch_from_scenario(sc);
      // The scenario's frame gaps too, unless given: a draw jezero train could have made.
      if (o.frame_gap_steps.empty())
        o.frame_gap_steps.assign(sc.episode.frame_gap_steps.begin(),
                                 sc.episode.frame_gap_steps.end());
    } else if (o.tiny) {
      arch = nn::tiny_fixture_arch();
    }
    nn::Bundle b = nn::make_random_bundle(arch, static_cast<std::uint64_t>(o.create_seed), 3,
                                          o.tiny ? 16 : 100, o.frame_gap_steps,
                                          o.per_agent_detectors, o.detectors_read_change);
    nn::write_bundle(o.bundle, b);
    spdlog::info("wrote a random bundle (seed {}) to {}", o.create_seed, o.bundle);
  }
  const nn::Bundle b = nn::read_bundle(o.bundle);
  fmt::print("bundle {} (format {})\n", o.bundle, b.format_version);
  fmt::print("  architecture: {}\n", b.arch.describe());
  fmt::print("  input: frame_t, frame_prev [B,3,{},{}] RGB = uint8/255\n", b.arch.image_px,
             b.arch.image_px);
  fmt::print("  actions: Fx = a0*{} N, Fy = a1*{} N, Fz = (a2+1)/2*{} N\n",
             b.action_scaling.thrust_xy_max_n, b.action_scaling.thrust_xy_max_n,
             b.action_scaling.thrust_z_max_n);
  for (const auto& a : b.agents) {
    fmt::print("  agent {} ({}), altitude [{}, {}), frame_prev {} control period{} back\n", a.index,
               a.file, band(a.band.min_m), band(a.band.max_m), a.frame_gap_steps,
               a.frame_gap_steps == 1 ? "" : "s");
    print_graph(a.graph, a.file);
    if (!a.ensemble.empty()) {
      fmt::print("    flies the mean action of {} networks: {} and\n", a.networks(), a.file);
      for (const nn::EnsembleMember& e : a.ensemble) {
        fmt::print("    {}\n", e.file);
        print_graph(e.graph, e.file);
      }
    }
    fmt::print("    DeepSHAP background ({}): {} samples of {} features{}\n", a.background_file,
               a.background.size(), a.background.features.rows(),
               a.background.summary ? ", weighted summary" : "");
  }
  fmt::print("  {} ({})\n",
             b.detector_per_agent() ? "detectors, one per agent" : "detector, for every agent",
             b.detectors.size());
  for (const nn::DetectorModel& d : b.detectors) {
    fmt::print("    {}, alarm threshold {}\n", d.file, d.threshold);
    print_graph(d.graph, d.file);
  }
  fmt::print("  training: {} (seed {}, {:.1f} s)\n", b.training.command, b.training.seed,
             b.training.wall_time_s);
  for (const auto& [k, v] : b.training.evaluation) fmt::print("    {} = {}\n", k, v);
  fmt::print("  scenario sha256 {}\n", b.scenario_sha256.empty() ? "(none)" : b.scenario_sha256);
  fmt::print("  files:\n");
  for (const auto& [name, hash] : b.file_sha256) fmt::print("    {}  {}\n", hash, name);
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto o = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "validate a model bundle and print its networks, sizes and hashes");
  cmd->add_option("bundle", o->bundle, "model bundle folder")->required();
  cmd->add_option(
      "--create-random", o->create_seed,
      "first write a bundle of randomly initialised networks (default widths) with this seed");
  cmd->add_flag("--tiny", o->tiny, "with --create-random: tiny widths (test fixtures)");
  cmd->add_option("--widths-of", o->widths_of,
                  "with --create-random: the networks and frame gaps of this scenario TOML file");
  cmd->add_flag("--per-agent-detectors", o->per_agent_detectors,
                "with --create-random: one detector per agent (detectorK.onnx)");
  cmd->add_flag("--detectors-read-change", o->detectors_read_change,
                "with --create-random: detectors that read the SHAP rows and then their change "
                "since the step before (manifest detector.reads)");
  cmd->add_option("--frame-gap-steps", o->frame_gap_steps,
                  "with --create-random: each agent's frame gap in control periods (1 where "
                  "omitted; [episode] frame_gap_steps)")
      ->check(CLI::Range(1, nn::kMaxFrameGapSteps));
  cmd->callback([o] { run_inspect(*o); });
}

}  // namespace jezero::app
