#include "trainer/dagger.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "common/progress.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {

nn::Mat<float> features_of(const nn::Extractor<float>& extractor, const FrameSet& frames) {
  const int n = frames.samples();
  nn::Mat<float> out;
  typename nn::Extractor<float>::Pass pass;
  nn::Mat<float> ft, fp;
  std::vector<int> idx;
  constexpr int kChunk = 512;
  for (int at = 0; at < n; at += kChunk) {
    idx.resize(static_cast<std::size_t>(std::min(kChunk, n - at)));
    std::iota(idx.begin(), idx.end(), at);
    frames.gather(idx, ft, fp, nullptr);
    const nn::Mat<float>& f = extractor.forward(ft, fp, pass);
    if (at == 0) out.resize(f.rows(), n);
    out.middleCols(at, static_cast<Eigen::Index>(idx.size())) = f;
  }
  return out;
}

double clone_expert(Sac& sac, const nn::Mat<float>& features, const std::vector<DemoStep>& steps,
                    int updates, int batch, nn::Rng& rng) {
  if (steps.empty() || updates <= 0) return 0.0;
  nn::Mat<float> f(features.rows(), batch), y(3, batch);
  double loss = 0;
  for (int u = 0; u < updates; ++u) {
    for (int j = 0; j < batch; ++j) {
      const auto i = static_cast<Eigen::Index>(rng.next() % steps.size());
      f.col(j) = features.col(i);
      for (int a = 0; a < 3; ++a) y(a, j) = steps[static_cast<std::size_t>(i)].expert_action[a];
    }
    loss = sac.behaviour_clone(f, y);
  }
  return loss;
}

OnPolicyFlights fly_and_label(sim::LandingEnv& env, int k, nn::Actor<float>& actor,
                              const sim::BaselineController& expert, double expert_share,
                              int episodes, const std::function<void(int)>& reset, BandData& data,
                              nn::Rng& rng) {
  const sim::Scenario& sc = env.scenario();
  FrameActor run(sc.camera.image_px);
  OnPolicyFlights out;
  Progress progress(fmt::format("agent {} DAgger flights", k), episodes, "flights");
  for (int e = 0; e < episodes; ++e) {
    reset(e);
    FrameChain<std::int32_t> chain;
    enter_segment(data, env, chain);
    std::string outcome;
    while (outcome.empty()) {
      const sim::LanderState s = env.state();
      const sim::Observation& o = env.observation();
      run.run(actor, o.current.ptr<std::uint8_t>(), o.previous.ptr<std::uint8_t>());
      const Eigen::Vector3d label = expert.action(s, env.v0_mps()).cwiseMax(-1).cwiseMin(1);
      Eigen::Vector3d a(run.action()[0], run.action()[1], run.action()[2]);
      if (rng.uniform() < expert_share) a = label;
      const sim::StepResult& r = env.step(a);
      record_step(data, env, k, s, chain, a, label, r);
      ++out.steps;
      outcome = band_exit(r, k);
    }
    ++out.outcomes[outcome];
    progress.update(e + 1, fmt::format("{} samples, {} handed over", out.steps,
                                       out.outcomes["handed_over"] + out.outcomes["landed"]));
  }
  progress.finish(fmt::format("{} samples", out.steps));
  return out;
}

BestIterate BestIterate::from_rounds(const nlohmann::json& rounds) {
  BestIterate b;
  for (const auto& r : rounds) {
    if (r.contains("validation"))
      b.offer(r.at("round").get<int>() - 1, r["validation"].at("goal_count").get<int>());
  }
  return b;
}

bool BestIterate::offer(int after, int goal_count) {
  if (goal_count < count_) return false;
  after_ = after;
  count_ = goal_count;
  return true;
}

}  // namespace jezero::trainer
