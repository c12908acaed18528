// jezero bench: throughput measured in one run, so figures can be compared
// with each other. `bench sim` measures simulator steps per second, rendering
// included, on one pinned core, with the baseline controller flying.
#include <sched.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/bench_infer.hpp"
#include "app/commands.hpp"
#include "common/atomic_file.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::app {
namespace {

struct BenchSimOptions {
  std::string scenario = "configs/jezero.toml";
  int steps = 20000;
  std::uint64_t seed = 7000000;
  int core = 0;
  std::string json;
};

using Clock = std::chrono::steady_clock;

void run_bench_sim(const BenchSimOptions& o) {
  if (o.core >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.core, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      spdlog::warn("could not pin to core {}", o.core);
  }
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(scenario));
  sim::LandingEnv env(scenario, terrain);
  const sim::BaselineController baseline(scenario, env.dynamics());

  // Full steps: controller + dynamics + render + reward, over whole episodes
  // so every altitude band is in the mix.
  std::uint64_t seed = o.seed;
  env.reset(seed);
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(static_cast<std::size_t>(o.steps));
  int episodes = 1;
  const auto t0 = Clock::now();
  for (int i = 0; i < o.steps; ++i) {
    if (env.done()) {
      env.reset(++seed);
      ++episodes;
    }
    env.step(baseline.action(env.state(), env.v0_mps()));
    positions.push_back(env.state().p_m);
  }
  const double full_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // The camera alone, over the same positions.
  cv::Mat frame;
  const auto t1 = Clock::now();
  for (const auto& p : positions) env.camera().render(p, frame);
  const double render_s = std::chrono::duration<double>(Clock::now() - t1).count();

  const double n = o.steps;
  nlohmann::json j = {{"steps", o.steps},
                      {"episodes", episodes},
                      {"core", o.core},
                      {"steps_per_s", n / full_s},
                      {"step_us", 1e6 * full_s / n},
                      {"render_us", 1e6 * render_s / n},
                      {"rest_of_step_us", 1e6 * (full_s - render_s) / n},
                      {"render_px", scenario.camera.render_px},
                      {"image_px", scenario.camera.image_px},
                      {"scenario_sha256", scenario.sha256}};
  spdlog::info(
      "sim: {:.0f} steps/s ({:.1f} us/step: render {:.1f} us, the rest {:.1f} us) over {} "
      "episodes on core {}",
      n / full_s, 1e6 * full_s / n, 1e6 * render_s / n, 1e6 * (full_s - render_s) / n, episodes,
      o.core);
  if (!o.json.empty()) write_file_atomic(o.json, j.dump(2) + "\n");
}

}  // namespace

void register_bench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "measure throughput and latency");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchSimOptions>();
  CLI::App* s = bench->add_subcommand("sim", "simulator steps per second, rendering included");
  s->add_option("--scenario", o->scenario, "scenario TOML file")->capture_default_str();
  s->add_option("--steps", o->steps, "steps to time")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  s->add_option("--seed", o->seed, "seed of the first episode")->capture_default_str();
  s->add_option("--core", o->core, "core to pin to (-1: no pinning)")->capture_default_str();
  s->add_option("--json", o->json, "also write the figures to this JSON file");
  s->callback([o] { run_bench_sim(*o); });
  register_bench_infer(*bench);
}

}  // namespace jezero::app
