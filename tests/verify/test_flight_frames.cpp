// The flights the calibration and the WCET inputs come from, on the tiny
// fixture with 6 s episodes: the FGSM step on uint8 pairs, the seed plan,
// what each of the three flights per initial state records, determinism,
// and the calibration's choice (every calibrated maximum is the maximum over
// all flown pairs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "codegen/float_model.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "verify/attack.hpp"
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
