// The attacks (trainer/attack_gradient.hpp, on one actor and on an
// ensemble band), the camera tamper hook (sim/frame_attack.hpp, LandingEnv)
// and the attack as a tamper (trainer/attack_tamper.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "common/rng.hpp"
#include "nn/frame_input.hpp"
#include "nn/networks.hpp"
#include "sim/frame_attack.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/attack_gradient.hpp"
#include "trainer/attack_tamper.hpp"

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

// |m(x') - m(x)|^2 of a band's mean action m, from each network's own
// forward pass (not FrameAttack's).
double band_shift(std::vector<nn::Actor<float>*> band, const Pair& x, const std::vector<float>& at,
                  const std::vector<float>& ap) {
  const auto n = static_cast<Eigen::Index>(x.t.size());
  auto map = [n](const std::vector<float>& v) {
    return nn::Mat<float>(Eigen::Map<const nn::Mat<float>>(v.data(), n, 1));
  };
  Eigen::Vector3d clean = Eigen::Vector3d::Zero(), adv = Eigen::Vector3d::Zero();
  nn::Actor<float>::Pass pass;
  for (nn::Actor<float>* a : band) {
    a->forward(map(x.t), map(x.prev), pass);
    clean += pass.action.cast<double>();
    a->forward(map(at), map(ap), pass);
    adv += pass.action.cast<double>();
  }
  return ((adv - clean) / static_cast<double>(band.size())).squaredNorm();
}

// An ensemble band flies the mean of its networks' actions: FGSM through all
// of them moves that mean more than noise of its size.
TEST(Fgsm, OnABandMovesTheMeanActionMoreThanRandomNoiseOfTheSameSize) {
  const int n = 3 * 6 * 6;
  Rng rng(7);
  FrameAttack attack(6);
  std::vector<float> at(static_cast<std::size_t>(n)), ap(at.size());
  double band = 0, noise = 0;
  for (std::uint64_t net = 0; net < 4; ++net) {
    nn::Actor<float> actor = random_actor(200 + net);
    std::vector<nn::Actor<float>> draws{random_actor(300 + net), random_actor(400 + net)};
    const std::vector<nn::Actor<float>*> all{&actor, &draws[0], &draws[1]};
    for (int k = 0; k < 10; ++k) {
      const Pair x = random_pair(rng, n);
      AttackOptions o;
      o.eps = 10.0 / 255.0;
      attack.perturb(actor, draws, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
      // What the attack reports is the band's shift, each network run apart.
      const double b = band_shift(all, x, at, ap);
      EXPECT_NEAR(attack.last_action_shift(), b, 1e-5 * (1.0 + b));
      band += b;
      o.method = AttackMethod::kRandomSign;
      attack.perturb(actor, draws, x.t.data(), x.prev.data(), o, rng, at.data(), ap.data());
      noise += attack.last_action_shift();
    }
  }
  EXPECT_GT(band, 2.0 * noise) << "band fgsm " << band << " random " << noise;
}

// The ensemble's attack with no draws is the single actor's, bit for bit,
// and that is the FGSM of the header written out here: the gradient of
// |tanh(mu(x')) - tanh(mu(x))|^2 at the random start, a signed step of eps
// from the clean pair.
TEST(Fgsm, EmptyDrawListIsTheSingleActorAttackBitForBit) {
  const int n = 3 * 6 * 6;
  nn::Actor<float> actor = random_actor(9);
  Rng pairs(13);
  for (const AttackMethod m :
       {AttackMethod::kFgsm, AttackMethod::kPgd, AttackMethod::kRandomSign}) {
    const Pair x = random_pair(pairs, n);
    AttackOptions o;
    o.method = m;
    o.eps = 5.0 / 255.0;
    FrameAttack one(6), band(6);
    std::vector<float> t1(static_cast<std::size_t>(n)), p1(t1.size()), t2(t1.size()), p2(t1.size());
    Rng r1(21), r2(21);
    one.perturb(actor, x.t.data(), x.prev.data(), o, r1, t1.data(), p1.data());
    band.perturb(actor, std::span<nn::Actor<float>>{}, x.t.data(), x.prev.data(), o, r2, t2.data(),
                 p2.data());
    EXPECT_EQ(t1, t2) << to_string(m);
    EXPECT_EQ(p1, p2) << to_string(m);
    EXPECT_EQ(one.last_action_shift(), band.last_action_shift()) << to_string(m);
    if (m != AttackMethod::kFgsm) continue;
    Rng r(21);
    nn::Mat<float> xt = Eigen::Map<const nn::Mat<float>>(x.t.data(), n, 1);
    nn::Mat<float> xp = Eigen::Map<const nn::Mat<float>>(x.prev.data(), n, 1);
    nn::Mat<float> dt(n, 1), dp(n, 1), st(n, 1), sp(n, 1);
    for (int i = 0; i < n; ++i) dt(i) = static_cast<float>(r.uniform(-o.eps, o.eps));
    for (int i = 0; i < n; ++i) dp(i) = static_cast<float>(r.uniform(-o.eps, o.eps));
    for (int i = 0; i < n; ++i) {
      st(i) = std::clamp(xt(i) + dt(i), 0.0f, 1.0f);
      sp(i) = std::clamp(xp(i) + dp(i), 0.0f, 1.0f);
    }
    nn::Actor<float>::Pass pass;
    actor.forward(xt, xp, pass);
    const nn::Mat<float> clean = pass.action;
    actor.forward(st, sp, pass);
    const nn::Mat<float> dmu =
        (2.0f * (pass.action - clean).array() * (1.0f - pass.action.array().square())).matrix();
    nn::Mat<float> gt, gp;
    actor.backward(pass, dmu, nullptr, nullptr, &gt, &gp);
    const float eps = static_cast<float>(o.eps);
    auto step = [eps](float v, float g, float start) {
      const float s = g > 0.0f ? 1.0f : g < 0.0f ? -1.0f : (start >= 0.0f ? 1.0f : -1.0f);
      return std::clamp(v + eps * s, 0.0f, 1.0f);
    };
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(t2[static_cast<std::size_t>(i)], step(xt(i), gt(i), dt(i))) << i;
      ASSERT_EQ(p2[static_cast<std::size_t>(i)], step(xp(i), gp(i), dp(i))) << i;
    }
  }
}

// The mean of networks that are one network is that network: draws that
// are copies of the actor attack as the actor alone.
TEST(Fgsm, DrawsThatAreCopiesOfTheActorAttackAsTheActorAlone) {
  const int n = 3 * 6 * 6;
  nn::Actor<float> actor = random_actor(31);
  Rng pairs(17);
  for (const AttackMethod m : {AttackMethod::kFgsm, AttackMethod::kPgd}) {
    for (int copies : {1, 2}) {
      std::vector<nn::Actor<float>> draws(static_cast<std::size_t>(copies), actor);
      const Pair x = random_pair(pairs, n);
      AttackOptions o;
      o.method = m;
      o.eps = 10.0 / 255.0;
      FrameAttack one(6), band(6);
      std::vector<float> t1(static_cast<std::size_t>(n)), p1(t1.size()), t2(t1.size()),
          p2(t1.size());
      Rng r1(5), r2(5);
      one.perturb(actor, x.t.data(), x.prev.data(), o, r1, t1.data(), p1.data());
      band.perturb(actor, draws, x.t.data(), x.prev.data(), o, r2, t2.data(), p2.data());
      EXPECT_EQ(t1, t2) << to_string(m) << ", " << copies << " copies";
      EXPECT_EQ(p1, p2) << to_string(m) << ", " << copies << " copies";
      EXPECT_GT(one.last_action_shift(), 0.0);
      // One copy: (a + a) / 2 is a, exactly; two: (a + a + a) / 3 rounds.
      EXPECT_NEAR(band.last_action_shift(), one.last_action_shift(),
                  copies == 1 ? 0.0 : 1e-6 * one.last_action_shift())
          << to_string(m) << ", " << copies << " copies";
    }
  }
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

// The tamper attacks the flying band's networks: with draws beside agent
// 1's actor, the pair the agent receives is the band's FGSM (rounded to the
// camera's uint8), not its actor's alone.
TEST(AttackTamper, AttacksTheMeanOfTheFlyingBand) {
  const sim::Scenario sc =
      sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv env(sc, terrain);
  const int px = sc.camera.image_px;
  nn::ArchSpec arch = small_arch();
  arch.image_px = px;
  std::vector<nn::Actor<float>> actors;
  for (std::uint64_t k = 0; k < 3; ++k) {
    actors.emplace_back(arch);
    Rng r(50 + k);
    actors.back().init(r);
  }
  std::vector<std::vector<nn::Actor<float>>> ensembles(3), none;
  for (std::uint64_t k = 0; k < 2; ++k) {
    ensembles[0].emplace_back(arch);
    Rng r(60 + k);
    ensembles[0].back().init(r);
  }
  AttackOptions o;
  o.eps = 10.0 / 255.0;
  const auto seen_under = [&](std::vector<std::vector<nn::Actor<float>>>& draws) {
    BandActors band{actors, draws};
    AttackTamper tamper(band, px, o, {0, 1}, 77);
    env.set_camera_tamper(&tamper);
    env.reset(42);
    EXPECT_TRUE(tamper.attacked_last());
    // What the agent receives (the tamper's pair while it is set).
    auto seen = std::pair{env.observation().current.clone(), env.observation().previous.clone()};
    env.set_camera_tamper(nullptr);
    return seen;
  };
  const auto [band_t, band_prev] = seen_under(ensembles);
  const auto [alone_t, alone_prev] = seen_under(none);
  ASSERT_EQ(env.agent(), 1);
  // The band's attack on the camera's pair, as FrameAttack makes it.
  const std::size_t n = static_cast<std::size_t>(3 * px * px);
  std::vector<float> t(n), prev(n), adv_t(n), adv_prev(n);
  nn::frame_hwc_to_chw(env.true_observation().current.ptr<std::uint8_t>(), px, t.data());
  nn::frame_hwc_to_chw(env.true_observation().previous.ptr<std::uint8_t>(), px, prev.data());
  FrameAttack attack(px);
  Rng rng(77);
  attack.perturb(actors[0], ensembles[0], t.data(), prev.data(), o, rng, adv_t.data(),
                 adv_prev.data());
  cv::Mat want_t(px, px, CV_8UC3), want_prev(px, px, CV_8UC3);
  nn::frame_chw_to_hwc(adv_t.data(), px, want_t.ptr<std::uint8_t>());
  nn::frame_chw_to_hwc(adv_prev.data(), px, want_prev.ptr<std::uint8_t>());
  auto same = [](const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF) == 0; };
  EXPECT_TRUE(same(band_t, want_t));
  EXPECT_TRUE(same(band_prev, want_prev));
  EXPECT_FALSE(same(band_t, alone_t) && same(band_prev, alone_prev));
  BandActors short_list{actors, std::vector<std::vector<nn::Actor<float>>>(2)};
  EXPECT_THROW(AttackTamper(short_list, px, o, {0, 1}, 77), std::invalid_argument);
}

}  // namespace
}  // namespace jezero::trainer
