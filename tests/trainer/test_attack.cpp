// The attacks (trainer/attack_gradient.hpp) and the camera tamper hook
// (sim/frame_attack.hpp, LandingEnv).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/rng.hpp"
#include "nn/networks.hpp"
#include "sim/frame_attack.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/attack_gradient.hpp"

namespace jezero::trainer {
namespace {

nn::ArchSpec small_arch() {
  nn::ArchSpec a;
  a.image_px = 6;
  a.conv_channels = {2, 3, 2};
  a.extractor_dense = {16, 8, 6};
  a.actor_hidden = {16, 16, 16};
  a.critic_hidden = {8, 8};
  a.detector_lstm = 5;
  a.detector_dense = 4;
  return a;
}

struct Pair {
  std::vector<float> t, prev;
};

// Values spread over [0, 1] with some exactly at 0 and 1, so the clip is hit.
Pair random_pair(Rng& rng, int n) {
  Pair p{std::vector<float>(static_cast<std::size_t>(n)),
         std::vector<float>(static_cast<std::size_t>(n))};
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    p.t[static_cast<std::size_t>(i)] =
        u < 0.1 ? 0.0f
                : (u > 0.9 ? 1.0f : static_cast<float>(std::round(rng.uniform() * 255) / 255));
    p.prev[static_cast<std::size_t>(i)] = static_cast<float>(std::round(rng.uniform() * 255) / 255);
  }
  return p;
}

nn::Actor<float> random_actor(std::uint64_t seed) {
  nn::Actor<float> actor(small_arch());
  Rng rng(seed);
  actor.init(rng);
  return actor;
}

TEST(Fgsm, MovesEveryValueByExactlyEpsOrHitsTheClip) {
  nn::Actor<float> actor = random_actor(3);
  const int n = 3 * 6 * 6;
  Rng rng(11);
  FrameAttack attack(6);
  for (double eps_255 : {1.0, 5.0, 20.0}) {
    const Pair x = random_pair(rng, n);
    std::vector<float> at(static_cast<std::size_t>(n)), ap(at.size());
    AttackOptions o;
    o.eps = eps_255 / 255.0;
    attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
    int clipped = 0;
    for (int i = 0; i < n; ++i) {
      for (const auto& [clean, adv] :
           {std::pair{x.t[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(i)]},
            std::pair{x.prev[static_cast<std::size_t>(i)], ap[static_cast<std::size_t>(i)]}}) {
        const double d = std::abs(static_cast<double>(adv) - clean);
        const bool moved_eps = std::abs(d - o.eps) < 1e-6;
        const bool hit_clip = (adv == 0.0f || adv == 1.0f) && d <= o.eps + 1e-6;
        EXPECT_TRUE(moved_eps || hit_clip) << "value " << i << ": " << clean << " -> " << adv;
        clipped += (!moved_eps && hit_clip) ? 1 : 0;
      }
    }
    EXPECT_GT(clipped, 0) << "the test frames should exercise the clip";
  }
}

TEST(Fgsm, ChangesTheActionMoreThanRandomNoiseOfTheSameSize) {
  const int n = 3 * 6 * 6;
  Rng rng(5);
  FrameAttack attack(6);
  std::vector<float> at(static_cast<std::size_t>(n)), ap(at.size());
  double fgsm = 0, pgd = 0, noise = 0;
  for (std::uint64_t net = 0; net < 4; ++net) {
    nn::Actor<float> actor = random_actor(100 + net);
    for (int k = 0; k < 10; ++k) {
      const Pair x = random_pair(rng, n);
      AttackOptions o;
      o.eps = 10.0 / 255.0;
      o.method = AttackMethod::kFgsm;
      attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
      fgsm += attack.last_action_shift();
      o.method = AttackMethod::kPgd;
      attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
      pgd += attack.last_action_shift();
      for (int i = 0; i < n; ++i) {  // PGD stays in the eps ball and in [0, 1]
        EXPECT_LE(std::abs(at[static_cast<std::size_t>(i)] - x.t[static_cast<std::size_t>(i)]),
                  o.eps + 1e-6);
        EXPECT_GE(at[static_cast<std::size_t>(i)], 0.0f);
        EXPECT_LE(at[static_cast<std::size_t>(i)], 1.0f);
      }
      o.method = AttackMethod::kRandomSign;
      attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
      noise += attack.last_action_shift();
    }
  }
  EXPECT_GT(fgsm, 2.0 * noise) << "fgsm " << fgsm << " random " << noise;
  EXPECT_GT(pgd, fgsm) << "pgd " << pgd << " fgsm " << fgsm;
}

TEST(Fgsm, ZeroEpsLeavesTheFrames) {
  nn::Actor<float> actor = random_actor(1);
  const int n = 3 * 6 * 6;
  Rng rng(2);
  const Pair x = random_pair(rng, n);
  std::vector<float> at(static_cast<std::size_t>(n)), ap(at.size());
  FrameAttack attack(6);
  AttackOptions o;
  o.eps = 0.0;
  attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
  EXPECT_EQ(at, x.t);
  EXPECT_EQ(ap, x.prev);
  EXPECT_EQ(attack.last_action_shift(), 0.0);
  o.eps = 2.0;
  EXPECT_THROW(attack.perturb(actor, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data()),
               std::invalid_argument);
}

TEST(CameraTamper, ReplacesWhatTheAgentSeesAndKeepsTheTruth) {
  const sim::Scenario sc =
      sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv plain(sc, terrain), tampered(sc, terrain);
  sim::BenignTamper bright(sim::BenignKind::kBrightness, 0.1, {1, 2}, 1);
  tampered.set_camera_tamper(&bright);
  plain.reset(42);
  tampered.reset(42);
  auto same = [](const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF) == 0; };
  // Step 0 is outside the window [1, 3).
  EXPECT_TRUE(same(tampered.observation().current, plain.observation().current));
  const Eigen::Vector3d a(0.1, -0.2, 0.3);
  for (int step = 1; step <= 3; ++step) {
    plain.step(a);
    tampered.step(a);
    EXPECT_TRUE(same(tampered.true_observation().current, plain.observation().current));
    EXPECT_TRUE(same(tampered.true_observation().previous, plain.observation().previous));
    const bool in_window = step < 3;
    EXPECT_EQ(!same(tampered.observation().current, plain.observation().current), in_window)
        << "step " << step;
    if (in_window) {  // brightness +10 %, rounded and saturated
      cv::Mat expected;
      plain.observation().current.convertTo(expected, CV_8UC3, 1.1);
      EXPECT_TRUE(same(tampered.observation().current, expected));
    }
  }
  EXPECT_EQ(tampered.state().p_m, plain.state().p_m);  // the tamper does not touch physics
  tampered.set_camera_tamper(nullptr);
  EXPECT_TRUE(same(tampered.observation().current, plain.observation().current));
}

}  // namespace
}  // namespace jezero::trainer
