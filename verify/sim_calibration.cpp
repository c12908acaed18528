#include "verify/sim_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "common/progress.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/terrain.hpp"

namespace jezero::verify {
namespace {

std::vector<std::uint8_t> bytes_of(const cv::Mat& m) {
  if (!m.isContinuous() || m.type() != CV_8UC3) throw std::runtime_error("camera frame layout");
  return {m.data, m.data + m.total() * m.elemSize()};
}

}  // namespace

codegen::Calibration sim_calibration(const sim::Scenario& sc, const std::string& scenario_label,
                                     const CalibrationSettings& s) {
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv env(sc, terrain);
  const sim::BaselineController baseline(sc, env.dynamics());
  std::vector<std::vector<codegen::FramePair>> per_episode;
  Progress progress("calibration", s.episodes, "episodes");
  for (int e = 0; e < s.episodes; ++e) {
    std::vector<codegen::FramePair> ep;
    env.reset(s.seed + static_cast<std::uint64_t>(e));
    while (!env.done()) {
      ep.push_back(
          {bytes_of(env.observation().current), bytes_of(env.observation().previous), 0.0});
      env.step(baseline.action(env.state(), env.v0_mps()));
    }
    per_episode.push_back(std::move(ep));
    progress.update(e + 1);
  }
  progress.finish();
  std::size_t total = 0;
  for (const auto& ep : per_episode) total += ep.size();
  // Evenly spread over all episodes, so that every agent's band is seen.
  std::vector<codegen::FramePair> clean;
  const std::size_t stride = std::max<std::size_t>(1, total / static_cast<std::size_t>(s.frames));
  std::size_t i = 0;
  for (auto& ep : per_episode)
    for (auto& f : ep)
      if (i++ % stride == 0 && clean.size() < static_cast<std::size_t>(s.frames))
        clean.push_back(std::move(f));
  return codegen::with_attack_standin(
      std::move(clean),
      fmt::format("simulator, scenario {}, {} baseline episodes from seed {}", scenario_label,
                  s.episodes, s.seed),
      s.seed);
}

}  // namespace jezero::verify
