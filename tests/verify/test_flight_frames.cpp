// The flights the calibration and the WCET inputs come from, on the tiny
// fixture with 6 s episodes: the FGSM step on uint8 pairs (also on an
// ensemble band's mean action), the seed plan, what each of the three
// flights per initial state records, determinism, an ensemble bundle flown
// and attacked as its mean, and the calibration's choice (every calibrated
// maximum is the maximum over all flown pairs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "codegen/float_model.hpp"
#include "common/rng.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "sim/baseline_controller.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/vision_policy.hpp"
#include "verify/attack.hpp"
#include "verify/camera_frame.hpp"
#include "verify/sim_calibration.hpp"

namespace jezero::verify {
namespace {

const std::string kRoot = JEZERO_SOURCE_DIR;

nn::Bundle tiny() { return nn::read_bundle(kRoot + "/models/fixtures/tiny-random"); }

sim::Scenario short_scenario() {
  sim::Scenario sc = sim::load_scenario(kRoot + "/configs/jezero.toml");
  sc.episode.max_time_s = 6.0;  // 30 steps: the fixture's agents would fly long
  return sc;
}

// Every value moved by exactly 0 or eps, or clipped at 0 / 255.
void expect_within_eps(const std::vector<std::uint8_t>& clean,
                       const std::vector<std::uint8_t>& attacked, int eps) {
  ASSERT_EQ(clean.size(), attacked.size());
  int moved = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    const int d = std::abs(int{attacked[i]} - int{clean[i]});
    const bool clipped = attacked[i] == 0 || attacked[i] == 255;
    ASSERT_TRUE(d == 0 || d == eps || (clipped && d < eps)) << i << ": " << d;
    moved += d > 0 ? 1 : 0;
  }
  EXPECT_GT(moved, static_cast<int>(clean.size()) / 2);  // FGSM moves (nearly) every value
}

TEST(FlightFrameSeed, Bit61SetAbovePlanSeedsAndNeverATrainingOrDataSetSeed) {
  constexpr std::uint64_t kBit61 = std::uint64_t{1} << 61;
  EXPECT_EQ(flight_frame_seed(1000, 0), kBit61 + 1000);
  EXPECT_EQ(flight_frame_seed(1000, 7), kBit61 + 1007);
  for (std::uint64_t s : {std::uint64_t{0}, std::uint64_t{8000}, ~std::uint64_t{0}}) {
    const std::uint64_t f = flight_frame_seed(s, 3);
    EXPECT_NE(f & kBit61, 0u);
    EXPECT_EQ(f >> 62, 0u);  // bit 63: training, bit 62: the detector's flights
  }
}

TEST(FgsmFrames, MovesEveryValueByEpsOrClipsAndIsDeterministic) {
  nn::Bundle b = tiny();
  nn::Actor<float> actor = nn::actor_from_graph(b.agents[0].graph, b.arch, b.agents[0].file);
  const int px = b.arch.image_px;
  std::vector<std::uint8_t> t(static_cast<std::size_t>(3 * px * px)), p(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = static_cast<std::uint8_t>((i * 37) % 256);  // includes 0 and 255: clipping
    p[i] = static_cast<std::uint8_t>((i * 11 + 5) % 256);
  }
  FgsmFrames fgsm(px);
  auto at = t, ap = p;
  fgsm.attack(actor, 10.0, 42, 3, at.data(), ap.data());
  expect_within_eps(t, at, 10);
  expect_within_eps(p, ap, 10);
  EXPECT_GT(fgsm.last_action_shift(), 0.0);
  auto bt = t, bp = p;
  FgsmFrames other(px);
  other.attack(actor, 10.0, 42, 3, bt.data(), bp.data());
  EXPECT_EQ(at, bt);
  EXPECT_EQ(ap, bp);
}

// The tiny fixture's agent `k` (1-based) with the same agent of two other
// random bundles of its shapes as its draws: an ensemble band.
struct Band {
  nn::Actor<float> actor;
  std::vector<nn::Actor<float>> draws;
};
Band band_of(const nn::Bundle& b, int k) {
  const auto i = static_cast<std::size_t>(k - 1);
  Band out{nn::actor_from_graph(b.agents[i].graph, b.arch, b.agents[i].file), {}};
  for (std::uint64_t seed : {2, 3}) {
    const nn::Bundle other = nn::make_random_bundle(b.arch, seed);
    out.draws.push_back(nn::actor_from_graph(other.agents[i].graph, b.arch, "draw"));
  }
  return out;
}

double shift(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).squaredNorm(); }

// FGSM on an ensemble band moves the mean action the band flies more than
// sign noise of the same eps; with no draws it is the single-actor call, and
// with a draw that is a copy of the actor it attacks as the actor alone.
TEST(FgsmFrames, OnABandMovesTheMeanActionItFlies) {
  const nn::Bundle b = tiny();
  const int px = b.arch.image_px;
  Band band = band_of(b, 2);
  std::vector<nn::Actor<float>> copy{band.actor};
  trainer::FrameActor run(px), member(px);
  FgsmFrames fgsm(px);
  const Attack noise{AttackKind::kSignNoise, 10.0};
  Rng rng(8);
  double attacked = 0, noisy = 0;
  for (int step = 0; step < 8; ++step) {
    std::vector<std::uint8_t> t(static_cast<std::size_t>(3 * px * px)), p(t.size());
    for (auto& v : t) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    for (auto& v : p) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    const auto mean = [&](const std::vector<std::uint8_t>& ft,
                          const std::vector<std::uint8_t>& fp) {
      return trainer::mean_action(run, member, band.actor, band.draws, ft.data(), fp.data());
    };
    const Eigen::Vector3d clean = mean(t, p);
    auto at = t, ap = p;
    fgsm.attack(band.actor, band.draws, 10.0, 42, step, at.data(), ap.data());
    expect_within_eps(t, at, 10);
    expect_within_eps(p, ap, 10);
    attacked += shift(mean(at, ap), clean);
    auto nt = t, np = p;
    attack_frames(noise, 42, step, nt, np);
    noisy += shift(mean(nt, np), clean);

    auto st = t, sp = p, et = t, ep = p, ct = t, cp = p;
    fgsm.attack(band.actor, 10.0, 42, step, st.data(), sp.data());
    const double alone = fgsm.last_action_shift();
    fgsm.attack(band.actor, {}, 10.0, 42, step, et.data(), ep.data());
    EXPECT_EQ(et, st) << step;
    EXPECT_EQ(ep, sp) << step;
    fgsm.attack(band.actor, copy, 10.0, 42, step, ct.data(), cp.data());
    EXPECT_EQ(ct, st) << step;
    EXPECT_EQ(cp, sp) << step;
    EXPECT_EQ(fgsm.last_action_shift(), alone) << step;  // (a + a) / 2 is a, exactly
  }
  EXPECT_GT(attacked, 2.0 * noisy) << "fgsm " << attacked << " sign noise " << noisy;
}

// An ensemble bundle's flights fly its bands' mean actions and are attacked
// through them: replayed here step by step, the agents' flights (clean and
// under FGSM) and the baseline's attacked copies are those of the mean.
TEST(FlyFrames, AnEnsembleFliesAndIsAttackedAsItsMean) {
  const nn::Bundle b = tiny();
  const sim::Scenario sc = short_scenario();
  FlightPlan plan;
  plan.initial_states = 1;
  plan.seed = 1000;
  plan.eps_255 = {10.0};
  nn::Bundle ens = b;
  std::vector<Band> bands;
  for (int k = 1; k <= 3; ++k) {
    bands.push_back(band_of(b, k));
    for (std::uint64_t seed : {2, 3}) {
      const nn::Bundle other = nn::make_random_bundle(b.arch, seed);
      ens.agents[static_cast<std::size_t>(k - 1)].ensemble.push_back(
          {"agent" + std::to_string(k) + "_draw" + std::to_string(seed) + ".onnx",
           other.agents[static_cast<std::size_t>(k - 1)].graph});
    }
  }
  const std::vector<FlightFrame> got = fly_frames(sc, ens, plan);
  const std::vector<FlightFrame> single = fly_frames(sc, b, plan);
  ASSERT_FALSE(got.empty());

  const std::uint64_t seed = flight_frame_seed(1000, 0);
  const int px = b.arch.image_px;
  sim::LandingEnv env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc)));
  trainer::FrameActor run(px), member(px);
  FgsmFrames fgsm(px);
  const sim::BaselineController baseline(sc, env.dynamics());
  for (int flight = 0; flight < 3; ++flight) {
    std::vector<const FlightFrame*> frames;
    for (const FlightFrame& f : got)
      if (f.flight == flight) frames.push_back(&f);
    ASSERT_FALSE(frames.empty()) << flight;
    env.reset(seed);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const FlightFrame& f = *frames[i];
      Band& band = bands.at(static_cast<std::size_t>(f.agent - 1));
      std::vector<std::uint8_t> t, p;
      copy_frame(env.observation().current, t);
      copy_frame(env.observation().previous, p);
      ASSERT_EQ(f.agent, env.agent());
      if (flight == 2) {  // the baseline: the camera's pair, then its FGSM copy
        if (f.eps_255 > 0.0)
          fgsm.attack(band.actor, band.draws, f.eps_255, seed, f.step, t.data(), p.data());
        ASSERT_EQ(f.t, t) << "baseline step " << f.step << ", eps " << f.eps_255;
        ASSERT_EQ(f.prev, p) << "baseline step " << f.step << ", eps " << f.eps_255;
        if (i + 1 < frames.size() && frames[i + 1]->step == f.step) continue;  // its copy next
        env.step(baseline.action(env.state(), env.v0_mps()));
        continue;
      }
      ASSERT_EQ(f.eps_255, flight == 1 ? 10.0 : 0.0);
      if (flight == 1) fgsm.attack(band.actor, band.draws, 10.0, seed, f.step, t.data(), p.data());
      ASSERT_EQ(f.t, t) << "flight " << flight << " step " << f.step;
      ASSERT_EQ(f.prev, p) << "flight " << flight << " step " << f.step;
      env.step(trainer::mean_action(run, member, band.actor, band.draws, t.data(), p.data()));
    }
    ASSERT_TRUE(env.done()) << flight;
  }
  bool differs = got.size() != single.size();  // from the single networks' flights
  for (std::size_t i = 0; i < std::min(got.size(), single.size()) && !differs; ++i)
    differs = got[i].t != single[i].t;
  EXPECT_TRUE(differs) << "the draws changed no flight";
}

TEST(FlyFrames, ThreeFlightsPerStateAsPlannedAndDeterministic) {
  const nn::Bundle b = tiny();
  const sim::Scenario sc = short_scenario();
  FlightPlan plan;
  plan.initial_states = 2;
  plan.seed = 1000;
  plan.eps_255 = {5.0, 20.0};
  const std::vector<FlightFrame> f = fly_frames(sc, b, plan);
  ASSERT_FALSE(f.empty());
  // The first pair of every flight of state i is the camera's at seed 2^61 + 1000 + i.
  sim::LandingEnv env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc)));
  std::vector<int> steps(6, 0);
  int baseline_attacked = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const FlightFrame& x = f[i];
    ASSERT_GE(x.flight, 0);
    ASSERT_LT(x.flight, 6);
    if (i > 0) {
      ASSERT_GE(x.flight, f[i - 1].flight);  // plan order
    }
    const int state = x.flight / 3, kind = x.flight % 3;
    EXPECT_EQ(x.pilot, kind == 2 ? FramePilot::kBaseline : FramePilot::kAgents);
    if (kind == 0) {
      EXPECT_EQ(x.eps_255, 0.0);
    }
    if (kind == 1) {
      EXPECT_EQ(x.eps_255, plan.eps_255[static_cast<std::size_t>(state)]);
    }
    if (kind == 2 && x.eps_255 > 0.0) {
      // The attacked copy follows its clean pair of the same step, eps cycling.
      const FlightFrame& c = f[i - 1];
      ASSERT_EQ(c.step, x.step);
      ASSERT_EQ(c.eps_255, 0.0);
      if (x.step == 0) baseline_attacked = 0;  // each flight cycles from eps_255[0]
      EXPECT_EQ(x.eps_255, plan.eps_255[static_cast<std::size_t>(baseline_attacked++) % 2]);
      expect_within_eps(c.t, x.t, static_cast<int>(x.eps_255));
      expect_within_eps(c.prev, x.prev, static_cast<int>(x.eps_255));
    }
    if (x.eps_255 == 0.0) ++steps[static_cast<std::size_t>(x.flight)];
    if (x.step == 0 && x.eps_255 == 0.0) {
      env.reset(flight_frame_seed(1000, state));
      std::vector<std::uint8_t> cam(env.observation().current.data,
                                    env.observation().current.data + x.t.size());
      EXPECT_EQ(x.t, cam) << "flight " << x.flight;
    }
  }
  EXPECT_EQ(steps[1], 0);  // the attacked flights record only attacked pairs
  EXPECT_EQ(steps[4], 0);
  for (int fl : {0, 2, 3, 5}) EXPECT_GT(steps[static_cast<std::size_t>(fl)], 0) << fl;
  EXPECT_LE(steps[2], 31);  // 6 s at 0.2 s per step (and the pair at touchdown)

  const std::vector<FlightFrame> again = fly_frames(sc, b, plan);
  ASSERT_EQ(again.size(), f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(again[i].t, f[i].t) << i;
    ASSERT_EQ(again[i].prev, f[i].prev) << i;
    ASSERT_EQ(again[i].altitude_m, f[i].altitude_m) << i;
  }
}

// Max |value| per (agent, tensor) of one pair, as the generator calibrates.
std::vector<double> maxima(const std::vector<codegen::FAgent>& agents, const std::uint8_t* t,
                           const std::uint8_t* p) {
  std::vector<double> m;
  auto put = [&m](const std::vector<double>& v) {
    double x = 0.0;
    for (double y : v) x = std::max(x, std::abs(y));
    m.push_back(x);
  };
  for (const auto& a : agents) {
    const codegen::FAgentTrace tr = codegen::run_agent(a, t, p);
    for (std::size_t l = 0; l < tr.conv_t.size(); ++l) {
      put(tr.conv_t[l]);
      put(tr.conv_prev[l]);
    }
    for (const auto& v : tr.extractor) put(v);
    for (const auto& v : tr.head_pre) put(v);
    for (const auto& v : tr.head_post) put(v);
  }
  return m;
}

TEST(SimCalibration, CleanAndAttackedHoldEveryFlownMaximumAndAreDeterministic) {
  const nn::Bundle b = tiny();
  const sim::Scenario sc = short_scenario();
  CalibrationSettings s;
  s.episodes = 1;
  s.frames = 12;
  s.seed = 1000;
  const codegen::Calibration c = sim_calibration(sc, "short", b, s);
  // At least 12 of each (more when more pairs hold a maximum), clean first.
  std::size_t clean = 0;
  while (clean < c.frames.size() && c.frames[clean].eps == 0.0) ++clean;
  EXPECT_GE(clean, 12u);
  EXPECT_GE(c.frames.size() - clean, 12u);
  for (std::size_t i = clean; i < c.frames.size(); ++i) EXPECT_GT(c.frames[i].eps, 0.0) << i;

  FlightPlan plan;
  plan.initial_states = 1;
  plan.seed = 1000;
  plan.eps_255 = sc.detector.eps_255;
  const std::vector<FlightFrame> all = fly_frames(sc, b, plan);
  std::vector<codegen::FAgent> agents;
  for (std::size_t k = 0; k < b.agents.size(); ++k) agents.push_back(codegen::float_agent(b, k));
  for (const bool attacked : {false, true}) {
    std::vector<double> flown, calibrated;
    auto fold = [](std::vector<double>& into, const std::vector<double>& m) {
      if (into.empty()) into.assign(m.size(), 0.0);
      for (std::size_t k = 0; k < m.size(); ++k) into[k] = std::max(into[k], m[k]);
    };
    for (const auto& f : all)
      if ((f.eps_255 > 0.0) == attacked) fold(flown, maxima(agents, f.t.data(), f.prev.data()));
    for (const auto& f : c.frames)
      if ((f.eps > 0.0) == attacked) fold(calibrated, maxima(agents, f.t.data(), f.prev.data()));
    ASSERT_EQ(flown.size(), calibrated.size());
    for (std::size_t k = 0; k < flown.size(); ++k)
      EXPECT_EQ(calibrated[k], flown[k]) << (attacked ? "attacked" : "clean") << " tensor " << k;
  }

  const codegen::Calibration again = sim_calibration(sc, "short", b, s);
  EXPECT_EQ(again.note, c.note);
  ASSERT_EQ(again.frames.size(), c.frames.size());
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    EXPECT_EQ(again.frames[i].t, c.frames[i].t) << i;
    EXPECT_EQ(again.frames[i].prev, c.frames[i].prev) << i;
  }
}

}  // namespace
}  // namespace jezero::verify
