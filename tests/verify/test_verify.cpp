// The verifier's parts on hand-made inputs: the stand-in attack, the
// campaign plan and its split, the report's aggregates and criteria, the
// flight library built from the golden tiny-fixture sources, which must give
// the bits of the same sources linked statically, and the closed loop's
// float pilot on an ensemble bundle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "jezero_flight.hpp"
#include "nn/bundle.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/vision_policy.hpp"
#include "verify/attack.hpp"
#include "verify/camera_frame.hpp"
#include "verify/campaign.hpp"
#include "verify/closed_loop.hpp"
#include "verify/flight_library.hpp"
#include "verify/report.hpp"

namespace jezero::verify {
namespace {

TEST(Attack, SignNoiseMovesEveryValueByEpsAndClips) {
  std::vector<std::uint8_t> t{0, 2, 100, 253, 255}, prev{128, 128, 128, 128, 128};
  const std::vector<std::uint8_t> t0 = t, prev0 = prev;
  attack_frames({AttackKind::kSignNoise, 5.0}, 42, 3, t, prev);
  const std::vector<std::vector<int>> allowed{{0, 5}, {0, 7}, {95, 105}, {248, 255}, {250, 255}};
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_TRUE(t[i] == allowed[i][0] || t[i] == allowed[i][1]) << i << ": " << int(t[i]);
    EXPECT_TRUE(prev[i] == 123 || prev[i] == 133) << i;
  }
  // Deterministic in (seed, step), different across steps.
  std::vector<std::uint8_t> t2 = t0, p2 = prev0;
  attack_frames({AttackKind::kSignNoise, 5.0}, 42, 3, t2, p2);
  EXPECT_EQ(t2, t);
  EXPECT_EQ(p2, prev);
  std::vector<std::uint8_t> big(256, 128), big2(256, 128), q(256, 128), q2(256, 128);
  attack_frames({AttackKind::kSignNoise, 5.0}, 42, 3, big, q);
  attack_frames({AttackKind::kSignNoise, 5.0}, 42, 4, big2, q2);
  EXPECT_NE(big, big2);
}

TEST(Attack, NoneLeavesFrames) {
  std::vector<std::uint8_t> t{1, 2, 3}, prev{4, 5, 6};
  attack_frames({AttackKind::kNone, 5.0}, 1, 0, t, prev);
  EXPECT_EQ(t, (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(prev, (std::vector<std::uint8_t>{4, 5, 6}));
  EXPECT_EQ(attack_kind_from_string("sign-noise"), AttackKind::kSignNoise);
  EXPECT_THROW(attack_kind_from_string("fgsm?"), std::invalid_argument);
}

TEST(Campaign, PlanFliesEverySeedWithBothPilots) {
  CampaignPlan p;
  p.first_seed = 10;
  p.episodes = 3;
  p.attacked_episodes = 2;
  p.eps_255 = {1, 5};
  const auto runs = plan_runs(p);
  ASSERT_EQ(runs.size(), 10u);
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, std::int64_t(i));
  EXPECT_EQ(runs[0].seed, 10u);
  EXPECT_EQ(runs[0].pilot, Pilot::kFloat);
  EXPECT_EQ(runs[1].seed, 10u);
  EXPECT_EQ(runs[1].pilot, Pilot::kFixed);
  EXPECT_EQ(runs[5].seed, 12u);
  EXPECT_FALSE(runs[5].attack.active());
  EXPECT_EQ(runs[6].seed, 10u);  // attacked: the same initial states again
  EXPECT_EQ(runs[6].attack.eps_255, 1.0);
  EXPECT_EQ(runs[9].seed, 11u);
  EXPECT_EQ(runs[9].attack.eps_255, 5.0);
  EXPECT_EQ(runs[9].pilot, Pilot::kFixed);
}

TEST(Campaign, RefusesTrainingSeeds) {
  CampaignPlan p;
  p.first_seed = (1ULL << 63) - 2;
  p.episodes = 5;
  p.attacked_episodes = 0;
  EXPECT_THROW(plan_runs(p), std::invalid_argument);
  p.first_seed = 0;
  p.attacked_episodes = 1;
  p.eps_255 = {};
  EXPECT_THROW(plan_runs(p), std::invalid_argument);
}

EpisodeResult flight(std::int64_t run, Pilot pilot, bool attacked, bool landed, double err_n,
                     std::int64_t steps, std::int64_t agree) {
  EpisodeResult r;
  r.run = run;
  r.seed = 5;
  r.pilot = pilot;
  if (attacked) r.attack = {AttackKind::kSignNoise, 5.0};
  r.landed = landed;
  r.outcome = landed ? "landed" : "crashed";
  r.touchdown_error_m = landed ? 1.0 : 30.0;
  r.fuel_kg = 100;
  r.tally.steps = steps;
  r.tally.thrust_error_max_n = {err_n, 0.0, err_n / 2};
  r.tally.thrust_error_sum_n = 3.0 * static_cast<double>(steps) * err_n / 4;  // mean err_n / 4
  r.tally.detector_steps = steps;
  r.tally.detector_agree = agree;
  return r;
}

Criteria criteria() {
  Criteria c;
  c.thrust_error_max_n = 40;
  c.thrust_error_mean_n = 10;
  return c;
}

TEST(Report, AllCriteriaMet) {
  ReportContext ctx;
  ctx.plan.episodes = 1;
  ctx.plan.attacked_episodes = 1;
  const std::vector<EpisodeResult> rs{
      flight(0, Pilot::kFloat, false, true, 8, 1000, 1000),
      flight(1, Pilot::kFixed, false, true, 12, 1000, 996),  // 1996 / 2000 = 99.8 %
      flight(2, Pilot::kFloat, true, false, 4, 500, 500),
      flight(3, Pilot::kFixed, true, true, 4, 500, 500)};
  const VerifyReport rep = make_report(ctx, rs, criteria());
  EXPECT_TRUE(rep.passed());
  EXPECT_TRUE(rep.failures().empty());
  const auto& s = rep.json["steps"];
  EXPECT_EQ(s["clean"]["steps"], 2000);
  EXPECT_DOUBLE_EQ(s["clean"]["detector_agreement"].get<double>(), 0.998);
  EXPECT_DOUBLE_EQ(s["all"]["thrust_error_max_n"].get<double>(), 12.0);
  // mean over axes and steps: (1000 * 2 + 1000 * 3 + 500 * 1 + 500 * 1) / 3000
  EXPECT_DOUBLE_EQ(s["all"]["thrust_error_mean_n"].get<double>(), 6000.0 / 3000.0);
  EXPECT_DOUBLE_EQ(rep.json["landing"]["float_attacked"]["success_rate"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(rep.json["landing"]["fixed_clean"]["success_rate"].get<double>(), 1.0);
  EXPECT_NE(rep.markdown.find("**PASS**"), std::string::npos);
}

TEST(Report, EachFailedCriterionIsNamed) {
  ReportContext ctx;
  const std::vector<EpisodeResult> rs{
      flight(0, Pilot::kFloat, false, true, 8, 1000, 1000),
      flight(1, Pilot::kFixed, false, false, 41, 1000, 980),  // 99.0 % agreement
      flight(2, Pilot::kFloat, true, false, 4, 100, 100),
      flight(3, Pilot::kFixed, true, false, 4, 100, 99)};  // 99.5 % on attacked steps: passes
  const VerifyReport rep = make_report(ctx, rs, criteria());
  EXPECT_FALSE(rep.passed());
  // One seed landed by the float pilot only is no evidence (p = 0.5).
  EXPECT_EQ(rep.failures(),
            (std::vector<std::string>{"detector_agreement_clean", "thrust_error_max"}));
  EXPECT_NE(rep.markdown.find("**FAIL**: failed `detector_agreement_clean`"), std::string::npos);
  EXPECT_FALSE(rep.json["passed"].get<bool>());
}

// The success criterion pairs the pilots by seed and fails only when the
// one-sided sign test on the discordant seeds falls below alpha: 5 of 5
// discordant seeds against the fixed-point pilot give p = 1/32.
TEST(Report, SuccessCriterionIsAPairedSignTest) {
  const auto run = [](int against_fixed, int against_float, int both) {
    std::vector<EpisodeResult> rs;
    std::int64_t k = 0;
    auto add = [&](bool float_landed, bool fixed_landed) {
      for (const auto& [pilot, landed] :
           {std::pair{Pilot::kFloat, float_landed}, std::pair{Pilot::kFixed, fixed_landed}}) {
        EpisodeResult r = flight(k, pilot, false, landed, 8, 100, 100);
        r.seed = static_cast<std::uint64_t>(1000 + k / 2);
        rs.push_back(r);
        ++k;
      }
    };
    for (int i = 0; i < against_fixed; ++i) add(true, false);
    for (int i = 0; i < against_float; ++i) add(false, true);
    for (int i = 0; i < both; ++i) add(true, true);
    return make_report(ReportContext{}, rs, criteria());
  };
  const VerifyReport five = run(5, 0, 3);
  EXPECT_EQ(five.failures(), std::vector<std::string>{"fixed_success_not_lower"});
  EXPECT_DOUBLE_EQ(five.json["success_test"]["p"].get<double>(), 1.0 / 32);
  EXPECT_EQ(five.json["success_test"]["paired_seeds"].get<int>(), 8);
  EXPECT_EQ(five.json["success_test"]["float_only"].get<int>(), 5);
  // 4 of 4 is p = 1/16: not below 0.05.
  EXPECT_TRUE(run(4, 0, 3).passed());
  // Discordant seeds both ways: 6 against, 2 for, p = (1 + 8 + 28) / 256.
  const VerifyReport mixed = run(6, 2, 0);
  EXPECT_DOUBLE_EQ(mixed.json["success_test"]["p"].get<double>(), 37.0 / 256);
  EXPECT_TRUE(mixed.passed());
  EXPECT_TRUE(run(0, 5, 0).passed());
  EXPECT_DOUBLE_EQ(run(0, 0, 4).json["success_test"]["p"].get<double>(), 1.0);
}

TEST(EpisodeResult, JsonRoundTripIsExact) {
  EpisodeResult r = flight(7, Pilot::kFixed, true, false, 0.1, 3, 2);
  r.touchdown_speed_mps = 0.1 + 0.2;
  r.tally.p_attack_error_max = 1.0 / 3.0;
  const EpisodeResult b = EpisodeResult::from_json(nlohmann::json::parse(r.to_json().dump()));
  EXPECT_EQ(b.to_json(), r.to_json());
  EXPECT_EQ(b.touchdown_speed_mps, r.touchdown_speed_mps);
}

// The golden tiny-fixture sources built by the verifier and loaded with
// dlopen, once per test process (a build takes seconds); removed at exit.
const FlightLibrary& golden_library() {
  struct Built {
    std::filesystem::path work =
        std::filesystem::temp_directory_path() / ("jezero_verify_lib_" + std::to_string(getpid()));
    std::unique_ptr<FlightLibrary> lib;
    Built() {
      std::filesystem::remove_all(work);
      std::filesystem::create_directories(work);
      compile_flight_library(std::string(JEZERO_SOURCE_DIR) + "/tests/codegen/golden/tiny-random",
                             work / "flight.so", CompileOptions{});
      lib = std::make_unique<FlightLibrary>(work / "flight.so");
    }
    ~Built() {
      lib.reset();
      std::filesystem::remove_all(work);
    }
  };
  static const Built built;
  return *built.lib;
}

// The golden library gives the same outputs as the same sources linked into
// this test.
TEST(FlightLibrary, DlopenedGoldenMatchesStaticBuild) {
  namespace gen = jezero::generated;
  const FlightLibrary& lib = golden_library();
  const shim::FlightConstants& c = lib.constants();
  EXPECT_EQ(c.frame_bytes, gen::kFrameBytes);
  EXPECT_EQ(c.features, gen::kFeatures);
  EXPECT_EQ(c.agents, gen::kAgents);
  EXPECT_EQ(c.features_frac[0], gen::kFeaturesFrac[0]);
  EXPECT_EQ(c.shap_frac, gen::kShapFrac);
  for (int k = 0; k < gen::kAgents; ++k)
    EXPECT_EQ(c.attack_threshold_q15[k], gen::kAttackThresholdQ15[k]) << "agent " << k + 1;
  EXPECT_EQ(c.thrust_z_max_n, gen::kThrustZMaxN);
  for (int alt : {-5, 2999, 3000, 39999, 40000, 100000}) {
    EXPECT_EQ(lib.select_agent(alt), gen::select_agent(alt)) << alt;
  }
  Rng rng(3);
  std::vector<std::uint8_t> ft(gen::kFrameBytes), fp(gen::kFrameBytes);
  std::int16_t before[gen::kActions * gen::kFeatures] = {};
  for (int trial = 0; trial < 30; ++trial) {
    for (auto& v : ft) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    for (auto& v : fp) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    const std::int32_t alt = trial * 2000;  // all three bands
    std::int16_t f1[gen::kFeatures], a1[gen::kActions], f2[gen::kFeatures], a2[gen::kActions];
    ASSERT_EQ(lib.gnc_step(ft.data(), fp.data(), alt, f1, a1),
              gen::gnc_step(ft.data(), fp.data(), alt, f2, a2));
    for (int i = 0; i < gen::kFeatures; ++i) ASSERT_EQ(f1[i], f2[i]) << trial << " feature " << i;
    for (int i = 0; i < gen::kActions; ++i) ASSERT_EQ(a1[i], a2[i]) << trial << " action " << i;
    const std::int32_t agent = gen::select_agent(alt);
    std::int16_t s1[gen::kActions * gen::kFeatures], s2[gen::kActions * gen::kFeatures], p1, p2;
    bool at1 = false, at2 = false;
    // The previous trial's matrix as the step before (its agent may differ:
    // the shim passes it on either way).
    const std::int16_t* b = trial > 0 ? before : nullptr;
    ASSERT_EQ(lib.monitor_step(agent, f1, b, s1, &p1, &at1),
              gen::monitor_step(agent, f2, b, s2, &p2, &at2));
    for (int i = 0; i < gen::kActions * gen::kFeatures; ++i) ASSERT_EQ(s1[i], s2[i]) << i;
    EXPECT_EQ(p1, p2);
    EXPECT_EQ(at1, at2);
    std::copy(s1, s1 + gen::kActions * gen::kFeatures, before);
  }
}

// The tiny fixture with every agent flown beside `draws` other networks:
// copies of its own (copies = true) or the same agent of random bundles.
nn::Bundle tiny_ensemble(bool copies) {
  nn::Bundle b = nn::read_bundle(std::string(JEZERO_SOURCE_DIR) + "/models/fixtures/tiny-random");
  for (std::size_t k = 0; k < b.agents.size(); ++k) {
    const nn::Graph g =
        copies ? b.agents[k].graph : nn::make_random_bundle(b.arch, 5).agents[k].graph;
    b.agents[k].ensemble = {{"agent" + std::to_string(k + 1) + "_draw2.onnx", g}};
  }
  return b;
}

// The float pilot flies the band's mean action and FGSM attacks it, DeepSHAP
// on the own network's features: the mean of a network and its copy flies
// as that network, bit for bit, and a float flight of other draws is the
// mean's, replayed here step by step.
TEST(ClosedLoop, FloatPilotFliesAndAttacksTheEnsembleMean) {
  sim::Scenario sc = sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  sc.episode.max_time_s = 6.0;  // 30 steps
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  const FlightLibrary& lib = golden_library();
  LoopSettings ls;
  ls.thrust_error_bound_n = 80.0;
  const nn::Bundle single =
      nn::read_bundle(std::string(JEZERO_SOURCE_DIR) + "/models/fixtures/tiny-random");
  const nn::Bundle copies = tiny_ensemble(true), other = tiny_ensemble(false);
  ClosedLoop one(sc, terrain, single, "single", lib, ls),
      twins(sc, terrain, copies, "copies", lib, ls), band(sc, terrain, other, "other", lib, ls);
  const std::uint64_t seed = 2000000;
  const Attack fgsm{AttackKind::kFgsm, 10.0};
  for (const Attack& a : {Attack{}, fgsm})
    for (const Pilot p : {Pilot::kFloat, Pilot::kFixed})
      EXPECT_EQ(twins.fly(0, seed, p, a).to_json(), one.fly(0, seed, p, a).to_json())
          << to_string(a.kind) << ", " << to_string(p);

  trainer::BandActors actors = trainer::band_actors(other);
  trainer::FrameActor run(other.arch.image_px), member(other.arch.image_px);
  FgsmFrames attack(other.arch.image_px);
  for (const Attack& a : {Attack{}, fgsm}) {
    const EpisodeResult r = band.fly(0, seed, Pilot::kFloat, a);
    EXPECT_NE(r.to_json(), one.fly(0, seed, Pilot::kFloat, a).to_json()) << to_string(a.kind);
    sim::LandingEnv env(sc, terrain);
    env.reset(seed);
    const double mass_kg = env.state().mass_kg;
    std::vector<std::uint8_t> t, prev;
    while (!env.done()) {
      copy_frame(env.observation().current, t);
      copy_frame(env.observation().previous, prev);
      const auto k = static_cast<std::size_t>(env.agent() - 1);
      if (a.kind == AttackKind::kFgsm)
        attack.attack(actors.actors[k], actors.ensembles[k], a.eps_255, seed, env.steps(), t.data(),
                      prev.data());
      env.step(trainer::mean_action(run, member, actors.actors[k], actors.ensembles[k], t.data(),
                                    prev.data()));
    }
    EXPECT_EQ(r.tally.steps, env.steps()) << to_string(a.kind);
    EXPECT_EQ(r.time_s, env.state().time_s) << to_string(a.kind);
    EXPECT_EQ(r.fuel_kg, mass_kg - env.state().mass_kg) << to_string(a.kind);
  }
  // Flown by the fixed pilot (the single networks' library), the clean
  // descent is the single bundle's: the float detector judges the own
  // networks' features alike, while the float action, the draws' mean, is
  // another.
  const EpisodeResult fixed = band.fly(0, seed, Pilot::kFixed, Attack{}),
                      fixed_one = one.fly(0, seed, Pilot::kFixed, Attack{});
  EXPECT_EQ(fixed.time_s, fixed_one.time_s);
  EXPECT_EQ(fixed.fuel_kg, fixed_one.fuel_kg);
  ASSERT_GT(fixed.tally.detector_steps, 0);
  EXPECT_EQ(fixed.tally.detector_steps, fixed_one.tally.detector_steps);
  EXPECT_EQ(fixed.tally.detector_agree, fixed_one.tally.detector_agree);
  EXPECT_EQ(fixed.tally.float_flags, fixed_one.tally.float_flags);
  EXPECT_EQ(fixed.tally.p_attack_error_max, fixed_one.tally.p_attack_error_max);
  EXPECT_NE(fixed.tally.thrust_error_sum_n, fixed_one.tally.thrust_error_sum_n);
}

TEST(FlightLibrary, CompileErrorNamesTheCommand) {
  const std::filesystem::path work =
      std::filesystem::temp_directory_path() / ("jezero_verify_bad_" + std::to_string(getpid()));
  std::filesystem::remove_all(work);
  std::filesystem::create_directories(work / "gen");
  std::filesystem::copy_file(
      std::string(JEZERO_SOURCE_DIR) + "/tests/codegen/golden/tiny-random/jezero_flight.hpp",
      work / "gen" / "jezero_flight.hpp");  // the shim compiles, the broken source does not
  std::ofstream(work / "gen" / "broken.cpp") << "int f() { return 1 }\n";
  try {
    compile_flight_library(work / "gen", work / "flight.so", CompileOptions{});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.cpp"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(work / "flight.so"));
  std::filesystem::remove_all(work);
}

}  // namespace
}  // namespace jezero::verify
