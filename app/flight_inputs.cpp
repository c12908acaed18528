// Frames from baseline flights, per agent band, clean and perturbed.
#include "app/flight_inputs.hpp"

#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "common/progress.hpp"
#include "common/rng.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::app {

namespace {

constexpr int kEps255[] = {1, 5, 10, 15, 20};

std::vector<std::uint8_t> bytes_of(const cv::Mat& m) {
  if (!m.isContinuous() || m.type() != CV_8UC3) throw std::runtime_error("camera frame layout");
  return {m.data, m.data + m.total() * m.elemSize()};
}

int agent_at(const nn::Bundle& b, double z_m) {
  for (const auto& a : b.agents)
    if (z_m >= a.band.min_m && z_m < a.band.max_m) return a.index;
  return b.agents.back().index;
}

void sign_noise(std::vector<std::uint8_t>& f, int eps, Rng& rng) {
  for (auto& v : f) {
    const int d = (rng.next() >> 63) ? eps : -eps;
    v = static_cast<std::uint8_t>(std::clamp(int{v} + d, 0, 255));
  }
}

wcet::InputRecord perturbed(const wcet::InputRecord& r, int eps, Rng& rng) {
  wcet::InputRecord p = r;
  p.eps_255 = static_cast<std::uint8_t>(eps);
  sign_noise(p.frame_t, eps, rng);
  sign_noise(p.frame_prev, eps, rng);
  return p;
}

}  // namespace

void add_flight_input_options(CLI::App& cmd, FlightInputOptions& o) {
  cmd.add_option("--scenario", o.scenario, "scenario TOML file")->capture_default_str();
  cmd.add_option("--episodes", o.episodes, "baseline descents that give the frames")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd.add_option("--per-agent", o.per_agent,
                 "clean frame pairs per agent (as many perturbed are added)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "seed of the first episode, the noise and the order")
      ->capture_default_str();
}

FlightInputs flight_inputs(const FlightInputOptions& o, const nn::Bundle& b) {
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(scenario));
  sim::LandingEnv env(scenario, terrain);
  const sim::BaselineController baseline(scenario, env.dynamics());
  std::vector<std::vector<wcet::InputRecord>> per_agent(b.agents.size());
  Progress progress("flight inputs", o.episodes, "episodes");
  for (int e = 0; e < o.episodes; ++e) {
    env.reset(o.seed + static_cast<std::uint64_t>(e));
    while (!env.done()) {
      const double z = env.state().p_m.z();
      wcet::InputRecord r;
      r.altitude_cm = static_cast<std::int32_t>(std::lround(z * 100.0));
      r.agent = static_cast<std::uint8_t>(agent_at(b, z));
      r.frame_t = bytes_of(env.observation().current);
      r.frame_prev = bytes_of(env.observation().previous);
      per_agent[static_cast<std::size_t>(r.agent - 1)].push_back(std::move(r));
      env.step(baseline.action(env.state(), env.v0_mps()));
    }
    progress.update(e + 1);
  }
  progress.finish();
  FlightInputs out;
  Rng rng(o.seed ^ 0x5747434554ULL);
  std::string counts;
  for (std::size_t k = 0; k < per_agent.size(); ++k) {
    const auto& all = per_agent[k];
    if (all.empty())
      throw std::runtime_error(
          fmt::format("the baseline flights never reached agent {}'s band", k + 1));
    const std::size_t want = static_cast<std::size_t>(o.per_agent);
    const std::size_t stride = std::max<std::size_t>(1, all.size() / want);
    std::size_t taken = 0;
    for (std::size_t i = 0; i < all.size() && taken < want; i += stride, ++taken)
      out.clean.push_back(all[i]);
    counts +=
        fmt::format("{}agent {}: {} of {}", counts.empty() ? "" : ", ", k + 1, taken, all.size());
    // The Cortex-M records: the middle of the band, clean and at the largest eps.
    const auto& mid = all[all.size() / 2];
    out.mcu_records.push_back(mid);
    out.mcu_records.push_back(perturbed(mid, 20, rng));
  }
  for (std::size_t i = 0; i < out.clean.size(); ++i) {
    out.records.push_back(out.clean[i]);
    out.records.push_back(perturbed(out.clean[i], kEps255[i % 5], rng));
  }
  // Seeded Fisher-Yates: samples in flight order would be ordered by flight phase.
  for (std::size_t i = out.records.size() - 1; i > 0; --i)
    std::swap(out.records[i], out.records[rng.next() % (i + 1)]);
  out.note = fmt::format(
      "Frame pairs from {} baseline descents of `{}` (seeds {}..{}), taken evenly per agent band "
      "({}), "
      "each also perturbed by random sign noise of eps in {{1,5,10,15,20}}/255 on both frames "
      "(a stand-in for FGSM until issue #5 lands), replayed in a seeded random order.",
      o.episodes, o.scenario, o.seed, o.seed + static_cast<std::uint64_t>(o.episodes) - 1, counts);
  return out;
}

}  // namespace jezero::app
