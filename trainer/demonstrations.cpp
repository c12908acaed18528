#include "trainer/demonstrations.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "common/progress.hpp"
#include "nn/rng.hpp"
#include "sim/baseline_controller.hpp"
#include "trainer/archive.hpp"

namespace jezero::trainer {

std::uint64_t training_seed(std::uint64_t run_seed, std::uint64_t stream, std::uint64_t index) {
  nn::Rng r(run_seed * 0x9E3779B97F4A7C15ULL ^ (stream << 40) ^ index);
  return r.next() | (std::uint64_t{1} << 63);
}

void save_band(std::ostream& o, const BandData& b) {
  archive::put(o, b.frames.px);
  archive::put(o, b.frames.targets);
  archive::put_vec(o, b.frames.frames);
  archive::put_vec(o, b.frames.current);
  archive::put_vec(o, b.frames.previous);
  archive::put_vec(o, b.frames.target);
  archive::put_vec(o, b.steps);
}

BandData load_band(std::istream& in) {
  BandData b;
  const int px = archive::get<int>(in);
  const int targets = archive::get<int>(in);
  b.frames = FrameSet(px, targets);
  b.frames.frames = archive::get_vec<std::uint8_t>(in);
  b.frames.current = archive::get_vec<std::int32_t>(in);
  b.frames.previous = archive::get_vec<std::int32_t>(in);
  b.frames.target = archive::get_vec<float>(in);
  b.steps = archive::get_vec<DemoStep>(in);
  return b;
}

void enter_segment(BandData& data, const sim::LandingEnv& env, FrameChain<std::int32_t>& chain) {
  chain.enter(env, [&](const std::uint8_t* bytes) { return data.frames.add_frame(bytes); });
}

void record_step(BandData& data, const sim::LandingEnv& env, int k, const sim::LanderState& before,
                 FrameChain<std::int32_t>& chain, const Eigen::Vector3d& action,
                 const Eigen::Vector3d& expert, const sim::StepResult& r) {
  const sim::Scenario& sc = env.scenario();
  float targets[kEstimatorTargets];
  encode_estimator_targets(sc, k, before, env.v0_mps(), targets);
  DemoStep d;
  d.cur = chain.current();
  d.prev = chain.previous();
  data.frames.add_sample(d.cur, d.prev, targets);
  d.next = data.frames.add_frame(env.observation().current.ptr<std::uint8_t>());
  chain.push(d.next, env);
  d.next_prev = chain.previous();
  encode_critic_state(sc, k, before, env.v0_mps(), d.state);
  encode_critic_state(sc, k, env.state(), env.v0_mps(), d.next_state);
  for (int i = 0; i < 3; ++i) {
    d.action[i] = static_cast<float>(action[i]);
    d.expert_action[i] = static_cast<float>(expert[i]);
  }
  d.reward = static_cast<float>(r.reward.total());
  d.terminal = sim::is_terminal(r.outcome);
  data.steps.push_back(d);
}

std::string band_exit(const sim::StepResult& r, int k) {
  if (r.outcome != sim::Outcome::kRunning) return std::string(sim::to_string(r.outcome));
  if (r.agent != k) return r.agent > k ? "handed_over" : "climbed_out";
  return "";
}

std::vector<BandData> collect_demonstrations(sim::LandingEnv& env, int episodes, double noise,
                                             std::uint64_t seed) {
  const sim::Scenario& sc = env.scenario();
  const int px = sc.camera.image_px;
  std::vector<BandData> bands(3);
  for (auto& b : bands) b.frames = FrameSet(px, kEstimatorTargets);
  const auto baseline = sim::BaselineController::labeller(sc, env.dynamics());
  nn::Rng rng(seed);
  const double keep = 0.9, fresh = std::sqrt(1 - keep * keep);
  Progress progress("demonstrations", episodes, "episodes");
  std::int64_t steps = 0;

  for (int e = 0; e < episodes; ++e) {
    env.reset(training_seed(seed, 1, static_cast<std::uint64_t>(e)));
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    int band = 0;  // agent of the current segment (0: none yet)
    FrameChain<std::int32_t> chain;
    while (!env.done()) {
      const int k = env.agent();
      BandData& bd = bands[static_cast<std::size_t>(k - 1)];
      const sim::LanderState s = env.state();
      if (k != band) {  // entering a band: its first observation
        bd.entries.push_back({s, env.v0_mps()});
        enter_segment(bd, env, chain);
        band = k;
      }
      for (int i = 0; i < 3; ++i) n[i] = keep * n[i] + fresh * noise * rng.normal();
      const Eigen::Vector3d expert = baseline.action(s, env.v0_mps()).cwiseMax(-1).cwiseMin(1);
      const Eigen::Vector3d a = (expert + n).cwiseMax(-1).cwiseMin(1);
      const sim::StepResult& r = env.step(a);
      ++steps;
      record_step(bd, env, k, s, chain, a, expert, r);
      if (r.agent != k) band = 0;  // left the band: the next step opens a new segment
    }
    progress.update(e + 1, fmt::format("{} steps", steps));
  }
  progress.finish(fmt::format("{} steps; band samples {} / {} / {}", steps,
                              bands[0].frames.samples(), bands[1].frames.samples(),
                              bands[2].frames.samples()));
  return bands;
}

}  // namespace jezero::trainer
