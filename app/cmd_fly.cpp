// jezero fly: flies episodes with a controller and writes what a GNC engineer
// reads first: a per-episode trajectory CSV, a summary JSON, Fig. 9 plots and,
// on request, the camera view as a video.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/commands.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/progress.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/flight.hpp"
#include "sim/flight_video.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::app {
namespace {

struct FlyOptions {
  std::string scenario = "configs/jezero.toml";
  std::string controller = "baseline";
  int episodes = 10;
  std::uint64_t seed = 1000000;
  std::string out = "out/fly";
  bool video = false;
  bool no_csv = false;
};

void run_fly(const FlyOptions& o, const std::string& command_line) {
  namespace fs = std::filesystem;
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  if (o.controller != "baseline" && o.controller != "labeller") {
    throw InputError("--controller", "",
                     "expected 'baseline' or 'labeller', got '" + o.controller + "'");
  }
  spdlog::info("scenario {} (sha256 {})", o.scenario, scenario.sha256.substr(0, 12));
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(scenario));
  sim::LandingEnv env(scenario, terrain);
  // "labeller": the baseline as the trainer's demonstrator ([train]
  // label_time_constant_s, label_touchdown_speed_mps).
  const sim::BaselineController baseline =
      o.controller == "labeller" ? sim::BaselineController::labeller(scenario, env.dynamics())
                                 : sim::BaselineController(scenario, env.dynamics());
  const sim::Policy policy = [&](const sim::LandingEnv& e) {
    return baseline.action(e.state(), e.v0_mps());
  };

  const fs::path out(o.out);
  fs::create_directories(out);
  std::vector<sim::FlightRecord> records;
  records.reserve(static_cast<std::size_t>(o.episodes));
  Progress progress("fly", o.episodes, "episodes");
  std::int64_t steps = 0;
  int landed = 0;
  for (int i = 0; i < o.episodes; ++i) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
    std::unique_ptr<sim::FlightVideo> video;
    sim::StepObserver observer;
    if (o.video && i == 0) {
      video = std::make_unique<sim::FlightVideo>(out / ("episode_" + std::to_string(seed) + ".avi"),
                                                 1.0 / scenario.lander.control_period_s);
      observer = [&](const sim::LandingEnv& e, const sim::FlightSample* s) { video->add(e, s); };
    }
    records.push_back(sim::fly_episode(env, seed, policy, observer));
    if (video) video->close();
    const sim::FlightRecord& r = records.back();
    steps += static_cast<std::int64_t>(r.samples.size());
    landed += r.success() ? 1 : 0;
    if (!o.no_csv) {
      sim::write_flight_csv(out / "trajectories" / ("episode_" + std::to_string(seed) + ".csv"), r,
                            scenario.sha256);
    }
    if (!r.success()) {
      spdlog::warn("episode seed {}: {} at ({:.1f}, {:.1f}, {:.2f}) m, {:.2f} m/s", seed,
                   sim::to_string(r.outcome), r.final_state.p_m.x(), r.final_state.p_m.y(),
                   r.final_state.p_m.z(), r.touchdown_speed_mps());
    }
    progress.update(i + 1, fmt::format("success {}/{}", landed, i + 1));
  }
  progress.finish(fmt::format("success {}/{}, {:.0f} steps/s", landed, o.episodes,
                              static_cast<double>(steps) / progress.elapsed_s()));

  nlohmann::json summary = sim::summarize_flights(records);
  summary["controller"] = o.controller;
  summary["first_seed"] = o.seed;
  summary["scenario"] = {{"file", o.scenario}, {"sha256", scenario.sha256}};
  summary["command"] = command_line;
  summary["wall_time_s"] = progress.elapsed_s();
  summary["steps"] = steps;
  write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
  sim::write_flight_plots(out / "fig9_trajectories.png", records);
  spdlog::info("success rate {:.2f}% ({} of {}); wrote {}",
               100.0 * summary["success_rate"].get<double>(), landed, o.episodes,
               (out / "summary.json").string());
}

}  // namespace

void register_fly(CLI::App& app) {
  auto o = std::make_shared<FlyOptions>();
  CLI::App* cmd = app.add_subcommand("fly", "fly landing episodes with a controller");
  cmd->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  cmd->add_option("--controller", o->controller,
                  "controller: baseline, or labeller (the trainer's demonstrator)")
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "number of episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the first episode (episode i uses seed + i)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_flag("--video", o->video, "write the first episode's camera view as a video");
  cmd->add_flag("--no-csv", o->no_csv, "skip the per-episode trajectory CSVs");
  cmd->callback([o] {
    run_fly(*o, "jezero fly --scenario " + o->scenario + " --controller " + o->controller +
                    " --episodes " + std::to_string(o->episodes) + " --seed " +
                    std::to_string(o->seed) + " --out " + o->out + (o->video ? " --video" : ""));
  });
}

}  // namespace jezero::app
