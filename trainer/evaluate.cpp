#include "trainer/evaluate.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/progress.hpp"
#include "common/stats.hpp"
#include "nn/rng.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/flight.hpp"
#include "sim/fuel_optimal.hpp"
#include "sim/terrain.hpp"
#include "trainer/bundle_scenario.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {

EvaluationResult evaluate_agents(const sim::Scenario& sc, sim::LandingEnv& env,
                                 const std::vector<nn::Actor<float>>& actors,
                                 std::uint64_t first_seed, int episodes,
                                 const std::filesystem::path& out_dir,
                                 const std::vector<std::vector<nn::Actor<float>>>& ensembles) {
  EvaluationResult res;
  VisionPolicy vision(actors, sc.camera.image_px, ensembles);
  std::vector<std::vector<std::vector<float>>> band_features(actors.size());  // per agent
  const sim::Policy agents = [&](const sim::LandingEnv& e) {
    const Eigen::Vector3d a = vision.act(e);
    band_features.at(static_cast<std::size_t>(e.agent() - 1)).push_back(vision.last_features());
    return a;
  };
  const sim::BaselineController baseline(sc, env.dynamics());
  const sim::Policy base = [&](const sim::LandingEnv& e) {
    return baseline.action(e.state(), e.v0_mps());
  };

  std::vector<sim::FlightRecord> flown, reference;
  std::vector<double> optimum_kg;  // NaN where the solver found no landing
  Progress progress("evaluation", episodes, "episodes");
  int landed = 0;
  for (int i = 0; i < episodes; ++i) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(i);
    flown.push_back(sim::fly_episode(env, seed, agents));
    reference.push_back(sim::fly_episode(env, seed, base));
    const sim::FuelOptimalResult opt =
        sim::solve_min_fuel(sc, env.dynamics(), flown.back().initial);
    optimum_kg.push_back(opt.converged && opt.landed ? opt.fuel_kg
                                                     : std::numeric_limits<double>::quiet_NaN());
    landed += flown.back().success() ? 1 : 0;
    progress.update(i + 1, fmt::format("agents landed {}/{}", landed, i + 1));
  }
  progress.finish(fmt::format("agents landed {}/{}", landed, episodes));

  nlohmann::json agents_j = sim::summarize_flights(flown);
  nlohmann::json base_j = sim::summarize_flights(reference);
  // Fuel beside the baseline and beside the minimum-fuel trajectory from the
  // same initial state, per episode (landed episodes only).
  std::vector<double> gap_baseline, gap_optimum, gap_baseline_optimum, optimum;
  nlohmann::json per_episode = nlohmann::json::array();
  for (int i = 0; i < episodes; ++i) {
    const auto& a = flown[static_cast<std::size_t>(i)];
    const auto& b = reference[static_cast<std::size_t>(i)];
    const double o = optimum_kg[static_cast<std::size_t>(i)];
    if (a.success() && b.success()) gap_baseline.push_back(a.fuel_used_kg() - b.fuel_used_kg());
    if (!std::isnan(o)) {
      optimum.push_back(o);
      if (a.success()) gap_optimum.push_back(a.fuel_used_kg() - o);
      if (b.success()) gap_baseline_optimum.push_back(b.fuel_used_kg() - o);
    }
    per_episode.push_back(
        {{"seed", a.seed},
         {"outcome", sim::to_string(a.outcome)},
         {"touchdown_error_m", a.touchdown_error_m()},
         {"touchdown_speed_mps", a.touchdown_speed_mps()},
         {"fuel_kg", a.fuel_used_kg()},
         {"flight_time_s", a.samples.empty() ? 0.0 : a.samples.back().t_s},
         {"end_altitude_m", a.final_state.p_m.z()},
         {"end_agent", a.samples.empty() ? 1 : a.samples.back().agent},
         {"baseline_fuel_kg", b.fuel_used_kg()},
         {"optimum_fuel_kg", std::isnan(o) ? nlohmann::json() : nlohmann::json(o)}});
  }
  res.summary = {{"first_seed", first_seed},
                 {"episodes", episodes},
                 {"agents", agents_j},
                 {"baseline", base_j},
                 {"optimum_fuel_kg", to_json(summarize(optimum))},
                 {"fuel_minus_baseline_kg", to_json(summarize(gap_baseline))},
                 {"fuel_minus_optimum_kg", to_json(summarize(gap_optimum))},
                 {"baseline_fuel_minus_optimum_kg", to_json(summarize(gap_baseline_optimum))},
                 {"per_episode", per_episode},
                 {"scenario_sha256", sc.sha256}};
  res.figures = {
      {"success_rate", agents_j["success_rate"].get<double>()},
      {"episodes", episodes},
      {"first_seed", static_cast<double>(first_seed)},
      {"touchdown_error_m_mean", agents_j["all"]["touchdown_error_m"]["mean"].get<double>()},
      {"touchdown_error_m_p95", agents_j["all"]["touchdown_error_m"]["p95"].get<double>()},
      {"touchdown_speed_mps_mean", agents_j["all"]["touchdown_speed_mps"]["mean"].get<double>()},
      {"touchdown_speed_mps_p95", agents_j["all"]["touchdown_speed_mps"]["p95"].get<double>()},
      {"fuel_used_kg_mean", agents_j["all"]["fuel_used_kg"]["mean"].get<double>()},
      {"baseline_success_rate", base_j["success_rate"].get<double>()},
      {"baseline_fuel_used_kg_mean", base_j["all"]["fuel_used_kg"]["mean"].get<double>()},
      {"optimum_fuel_kg_mean", summarize(optimum).mean},
      // NaN (null in JSON) when no episode landed: there is no gap to report.
      {"fuel_minus_optimum_kg_mean", gap_optimum.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                         : summarize(gap_optimum).mean}};

  // DeepSHAP backgrounds: per agent up to background_samples of its feature
  // vectors, evenly spread over what it flew.
  const int want = sc.detector.background_samples;
  const int F = actors.front().trunk.in();
  for (const auto& flown_features : band_features) {
    const int have = static_cast<int>(flown_features.size());
    const int n = std::max(1, std::min(want, have));
    nn::Mat<double> bg = nn::Mat<double>::Zero(F, n);
    for (int j = 0; j < n && have > 0; ++j) {
      const auto& f =
          flown_features[static_cast<std::size_t>(static_cast<std::int64_t>(j) * have / n)];
      for (int r = 0; r < F; ++r) bg(r, j) = f[static_cast<std::size_t>(r)];
    }
    res.background_features.push_back(std::move(bg));
  }

  std::filesystem::create_directories(out_dir);
  write_file_atomic(out_dir / "summary.json", res.summary.dump(2) + "\n");
  // The step logs of the agents' failed flights (the first kFailureLogs), so
  // that a failure can be read without flying it again.
  constexpr int kFailureLogs = 20;
  int logged = 0;
  for (const auto& a : flown) {
    if (a.success() || logged == kFailureLogs) continue;
    std::filesystem::create_directories(out_dir / "failed");
    sim::write_flight_csv(out_dir / "failed" / fmt::format("episode_{}.csv", a.seed), a, sc.sha256);
    ++logged;
  }
  sim::write_flight_plots(out_dir / "fig9_agents.png", flown);
  sim::write_flight_plots(out_dir / "fig9_baseline.png", reference);
  spdlog::info("evaluation: agents {:.2f}% landed, baseline {:.2f}%",
               100 * res.figures["success_rate"], 100 * res.figures["baseline_success_rate"]);
  return res;
}

EvaluationResult evaluate_bundle(const nn::Bundle& b, const std::string& bundle,
                                 const sim::Scenario& sc, std::uint64_t first_seed, int episodes,
                                 const std::filesystem::path& out_dir) {
  if (!b.scenario_sha256.empty() && b.scenario_sha256 != sc.sha256) {
    spdlog::warn("{} was trained on scenario sha256 {}, flying it on {} ({})", bundle,
                 b.scenario_sha256.substr(0, 12), sc.file.string(), sc.sha256.substr(0, 12));
  }
  check_frame_gaps(b, bundle, sc);
  if (b.agents.size() != 3)
    throw InputError(bundle, "agents", "expected 3 agents, got " + std::to_string(b.agents.size()));
  const BandActors agents = band_actors(b);
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv env(sc, terrain);
  return evaluate_agents(sc, env, agents.actors, first_seed, episodes, out_dir, agents.ensembles);
}

}  // namespace jezero::trainer
