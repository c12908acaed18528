#include "verify/sim_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>

#include "codegen/float_model.hpp"
#include "common/progress.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/terrain.hpp"
#include "trainer/vision_policy.hpp"
#include "verify/attack.hpp"
#include "verify/camera_frame.hpp"

namespace jezero::verify {
namespace {

struct Flyer {
  sim::LandingEnv env;
  // actors[k - 1] flies agent k's band, with the draws ensembles[k - 1]
  // beside it: the band's action is their mean (trainer::mean_action).
  trainer::BandActors band;
  trainer::FrameActor run, member;
  FgsmFrames fgsm;
  sim::BaselineController baseline;

  Flyer(const sim::Scenario& sc, const nn::Bundle& b)
      : env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc))),
        band(trainer::band_actors(b)),
        run(b.arch.image_px),
        member(b.arch.image_px),
        fgsm(b.arch.image_px),
        baseline(sc, env.dynamics()) {}

  FlightFrame frame(FramePilot pilot, int flight) {
    FlightFrame f;
    copy_frame(env.observation().current, f.t);
    copy_frame(env.observation().previous, f.prev);
    f.altitude_m = env.state().p_m.z();
    f.agent = env.agent();
    f.pilot = pilot;
    f.flight = flight;
    f.step = env.steps();
    return f;
  }

  // The agents fly on what they receive: the camera's pair, or its FGSM on
  // the band's mean action (an ensemble's, when the band has draws).
  void fly_agents(std::uint64_t seed, double eps_255, int flight, std::vector<FlightFrame>& out) {
    env.reset(seed);
    while (!env.done()) {
      FlightFrame f = frame(FramePilot::kAgents, flight);
      if (eps_255 > 0.0) {
        fgsm.attack(band.actor(f.agent), band.draws(f.agent), eps_255, seed, f.step, f.t.data(),
                    f.prev.data());
        f.eps_255 = eps_255;
      }
      const Eigen::Vector3d a = trainer::mean_action(
          run, member, band.actor(f.agent), band.draws(f.agent), f.t.data(), f.prev.data());
      out.push_back(std::move(f));
      env.step(a);
    }
  }

  void fly_baseline(std::uint64_t seed, const FlightPlan& p, int flight,
                    std::vector<FlightFrame>& out) {
    env.reset(seed);
    int attacked = 0;
    while (!env.done()) {
      FlightFrame f = frame(FramePilot::kBaseline, flight);
      if (!p.eps_255.empty() && f.step % std::max(1, p.attack_every) == 0) {
        FlightFrame a = f;
        a.eps_255 = p.eps_255[static_cast<std::size_t>(attacked++) % p.eps_255.size()];
        fgsm.attack(band.actor(a.agent), band.draws(a.agent), a.eps_255, seed, a.step, a.t.data(),
                    a.prev.data());
        out.push_back(std::move(f));
        out.push_back(std::move(a));
      } else {
        out.push_back(std::move(f));
      }
      env.step(baseline.action(env.state(), env.v0_mps()));
    }
  }
};

// The float trace of every tensor the generator calibrates, reduced to one
// max |value| per (agent, tensor): conv layers over both frames, extractor
// layers, head pre- and post-activations.
std::vector<double> tensor_maxima(const std::vector<codegen::FAgent>& agents,
                                  const FlightFrame& f) {
  std::vector<double> m;
  auto put = [&m](const std::vector<double>& v) {
    double x = 0.0;
    for (double y : v) x = std::max(x, std::abs(y));
    m.push_back(x);
  };
  for (const codegen::FAgent& a : agents) {
    const codegen::FAgentTrace t = codegen::run_agent(a, f.t.data(), f.prev.data());
    for (std::size_t l = 0; l < t.conv_t.size(); ++l) {
      put(t.conv_t[l]);
      put(t.conv_prev[l]);
    }
    for (const auto& v : t.extractor) put(v);
    for (const auto& v : t.head_pre) put(v);
    for (const auto& v : t.head_post) put(v);
  }
  return m;
}

// `n` pairs of `pool` (indices into all), or more when more than n distinct
// pairs hold a maximum: first, for every (agent, tensor), the pair that
// drives it highest, so that every calibrated maximum is the maximum over all
// flown pairs; then pairs spread evenly over the rest, in plan order, for the
// typical ranges DeepSHAP and the error figures see.
std::vector<std::size_t> choose(const std::vector<std::size_t>& pool,
                                const std::vector<std::vector<double>>& maxima, std::size_t n) {
  std::set<std::size_t> chosen;
  if (pool.empty()) return {};
  const std::size_t tensors = maxima[pool.front()].size();
  for (std::size_t k = 0; k < tensors; ++k) {
    std::size_t best = pool.front();
    for (std::size_t i : pool)
      if (maxima[i][k] > maxima[best][k]) best = i;  // the first of equals: deterministic
    chosen.insert(best);
  }
  const std::size_t want = std::min(n, pool.size());
  const std::size_t rest = want > chosen.size() ? want - chosen.size() : 0;
  for (std::size_t j = 0; j < rest; ++j) {
    // Evenly spaced; a pair already chosen gives way to the next free one.
    std::size_t at = j * pool.size() / rest;
    while (chosen.count(pool[at % pool.size()])) ++at;
    chosen.insert(pool[at % pool.size()]);
  }
  return {chosen.begin(), chosen.end()};
}

}  // namespace

std::string to_string(FramePilot p) { return p == FramePilot::kAgents ? "agents" : "baseline"; }

std::uint64_t flight_frame_seed(std::uint64_t seed, int state) {
  constexpr std::uint64_t kBit61 = std::uint64_t{1} << 61;
  return ((seed + static_cast<std::uint64_t>(state)) & (kBit61 - 1)) | kBit61;
}

std::vector<FlightFrame> fly_frames(const sim::Scenario& sc, const nn::Bundle& b,
                                    const FlightPlan& p) {
  if (b.agents.empty()) throw std::invalid_argument("fly_frames: the bundle has no agents");
  if (sc.camera.image_px != b.arch.image_px)
    throw std::invalid_argument(
        fmt::format("fly_frames: the scenario's camera gives {} px, the "
                    "bundle expects {} px",
                    sc.camera.image_px, b.arch.image_px));
  // Batch-1 work (the FGSM gradient): Eigen's threads only contend (on a
  // loaded 2-core machine a flight took 6 times longer with them).
  struct OneEigenThread {
    int was = Eigen::nbThreads();
    OneEigenThread() { Eigen::setNbThreads(1); }
    ~OneEigenThread() { Eigen::setNbThreads(was); }
  } one_thread;
  Flyer fl(sc, b);
  std::vector<FlightFrame> out;
  Progress progress("flight frames", 3 * p.initial_states, "flights");
  for (int i = 0; i < p.initial_states; ++i) {
    const std::uint64_t seed = flight_frame_seed(p.seed, i);
    const double eps =
        p.eps_255.empty() ? 0.0 : p.eps_255[static_cast<std::size_t>(i) % p.eps_255.size()];
    fl.fly_agents(seed, 0.0, 3 * i, out);
    progress.update(3 * i + 1);
    if (eps > 0.0) fl.fly_agents(seed, eps, 3 * i + 1, out);
    progress.update(3 * i + 2);
    fl.fly_baseline(seed, p, 3 * i + 2, out);
    progress.update(3 * i + 3);
  }
  progress.finish();
  return out;
}

std::string describe(const FlightPlan& p, const std::string& scenario_label) {
  std::string eps;
  for (double e : p.eps_255) eps += fmt::format("{}{:g}", eps.empty() ? "" : "/", e);
  return fmt::format(
      "simulator, scenario {}: {} initial states (seeds 2^61 + {}..{}), each flown by the "
      "bundle's float agents clean, by the agents under FGSM (eps {} of 255 by state) and by the "
      "baseline controller ({} also FGSM-attacked)",
      scenario_label, p.initial_states, p.seed,
      p.seed + static_cast<std::uint64_t>(std::max(1, p.initial_states)) - 1, eps,
      p.attack_every <= 1 ? std::string("every step")
                          : fmt::format("every {}th step", p.attack_every));
}

codegen::Calibration sim_calibration(const sim::Scenario& sc, const std::string& scenario_label,
                                     const nn::Bundle& b, const CalibrationSettings& s) {
  FlightPlan plan;
  plan.initial_states = s.episodes;
  plan.seed = s.seed;
  plan.eps_255 = sc.detector.eps_255;
  return calibration_from(fly_frames(sc, b, plan), b, s.frames, describe(plan, scenario_label));
}

codegen::Calibration calibration_from(const std::vector<FlightFrame>& all, const nn::Bundle& b,
                                      int frames, const std::string& source) {
  std::vector<codegen::FAgent> agents;
  for (std::size_t k = 0; k < b.agents.size(); ++k) agents.push_back(codegen::float_agent(b, k));
  // The float model of every agent on every pair: most of the calibration's
  // time, one pair per OpenMP iteration (each writes only its own row).
  std::vector<std::vector<double>> maxima(all.size());
  Progress progress("calibration ranges", static_cast<std::int64_t>(all.size()), "pairs");
  constexpr std::ptrdiff_t kChunk = 512;
  const auto n_all = static_cast<std::ptrdiff_t>(all.size());
  for (std::ptrdiff_t c0 = 0; c0 < n_all; c0 += kChunk) {
    const std::ptrdiff_t c1 = std::min(n_all, c0 + kChunk);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = c0; i < c1; ++i)
      maxima[static_cast<std::size_t>(i)] = tensor_maxima(agents, all[static_cast<std::size_t>(i)]);
    progress.update(c1);
  }
  progress.finish();
  std::vector<std::size_t> clean, attacked;
  for (std::size_t i = 0; i < all.size(); ++i)
    (all[i].eps_255 > 0.0 ? attacked : clean).push_back(i);

  codegen::Calibration c;
  const std::size_t n = static_cast<std::size_t>(std::max(0, frames));
  std::size_t taken[2] = {0, 0};
  for (const auto* pool : {&clean, &attacked})
    for (std::size_t i : choose(*pool, maxima, n)) {
      c.frames.push_back({all[i].t, all[i].prev, all[i].eps_255});
      ++taken[pool == &clean ? 0 : 1];
    }
  c.note = fmt::format(
      "{}; {} clean + {} FGSM pairs of the {} + {} flown, each set holding the pair that drives "
      "each tensor of each agent highest, the rest spread evenly over the flights",
      source, taken[0], taken[1], clean.size(), attacked.size());
  return c;
}

}  // namespace jezero::verify
