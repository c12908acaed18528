// The flight code of an ensemble bundle: generated, compiled with the flight
// flags and loaded as the verifier does, its gnc_step must fly the spec's
// rounded mean of the band's networks, bit for bit against the integer
// reference, and stay within the thrust bound of the float mean.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "codegen/codegen.hpp"
#include "codegen/reference.hpp"
#include "common/rng.hpp"
#include "nn/bundle.hpp"
#include "verify/flight_library.hpp"

namespace jezero::verify {
namespace {

// Agent 2 flies the mean of 3 networks (a sum that never ties), agent 3 of
// 2 (ties at odd sums), agent 1 its own: every path of gnc_step.
nn::Bundle ensemble_bundle() {
  nn::Bundle b = nn::make_random_bundle(nn::tiny_fixture_arch(), 11, 3, 16);
  const nn::Bundle other = nn::make_random_bundle(nn::tiny_fixture_arch(), 12, 3, 16);
  const nn::Bundle third = nn::make_random_bundle(nn::tiny_fixture_arch(), 13, 3, 16);
  b.agents[1].ensemble = {{"agent2_draw2.onnx", other.agents[1].graph},
                          {"agent2_draw3.onnx", third.agents[1].graph}};
  b.agents[2].ensemble = {{"agent3_draw2.onnx", other.agents[2].graph}};
  return b;
}

class EnsembleFlightCode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = std::filesystem::temp_directory_path() /
            ("jezero_ensemble_code_" + std::to_string(getpid()));
    std::filesystem::remove_all(work_);
    const codegen::Calibration cal = codegen::synthetic_calibration(24, 32, 1000);
    generated_ = new codegen::Generated(codegen::generate(ensemble_bundle(), cal.frames, cal.note));
    codegen::write_generated(*generated_, work_ / "gen");
    compile_flight_library(work_ / "gen", work_ / "flight.so", CompileOptions{});
    lib_ = new FlightLibrary(work_ / "flight.so");
  }
  static void TearDownTestSuite() {
    delete lib_;
    delete generated_;
    std::filesystem::remove_all(work_);
  }
  static inline std::filesystem::path work_;
  static inline codegen::Generated* generated_ = nullptr;
  static inline FlightLibrary* lib_ = nullptr;
};

TEST_F(EnsembleFlightCode, EmitsOneSourcePerDrawAndNamesTheMeanInTheReport) {
  const auto& files = generated_->emitted.files;
  // Numbered as the bundle's files: draw 1 is the agent's own network.
  EXPECT_TRUE(files.count("jezero_agent2_draw2.cpp"));
  EXPECT_TRUE(files.count("jezero_agent2_draw3.cpp"));
  EXPECT_TRUE(files.count("jezero_agent3_draw2.cpp"));
  EXPECT_FALSE(files.count("jezero_agent2_draw1.cpp"));
  EXPECT_FALSE(files.count("jezero_agent1_draw2.cpp"));
  EXPECT_NE(files.at("jezero_flight.cpp").find("target::mean_round_all<kActions, 3>"),
            std::string::npos);
  EXPECT_NE(files.at("jezero_flight.cpp").find("target::mean_round_all<kActions, 2>"),
            std::string::npos);
  EXPECT_NE(files.at("report.md").find("Agent 2 is an ensemble of 3 networks"), std::string::npos);
  EXPECT_NE(files.at("report.md").find("#### Agent 3, draw 2 of 2"), std::string::npos);
  // Each draw is quantised on its own: its tensors have their own formats.
  const codegen::QAgent& a2 = generated_->quantised.q.agents[1];
  ASSERT_EQ(a2.draws.size(), 2u);
  EXPECT_EQ(a2.draws[0].tensors.size(), a2.draws[1].tensors.size());
  EXPECT_GT(a2.draws[0].tensors.front().samples, 0);
}

TEST_F(EnsembleFlightCode, GncStepIsTheReferenceMeanBitForBit) {
  const codegen::QFlight& q = generated_->quantised.q;
  Rng rng(5);
  std::vector<std::uint8_t> ft(static_cast<std::size_t>(q.px * q.px * 3)), fp(ft.size());
  std::set<int> agents_seen;
  int differs_from_own = 0;
  for (int trial = 0; trial < 60; ++trial) {
    for (auto& v : ft) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    for (auto& v : fp) v = static_cast<std::uint8_t>(rng.next() & 0xFF);
    // All three bands (default: agent 1 above 400 m, agent 3 below 30 m).
    const std::int32_t alt = std::int32_t{1000 + 20000 * (trial % 3) * (trial % 3)} + trial;
    std::int16_t f[16], a[3], f_ref[16], a_ref[3];
    const std::int32_t agent = lib_->gnc_step(ft.data(), fp.data(), alt, f, a);
    ASSERT_EQ(agent, codegen::ref::select_agent(q, alt));
    agents_seen.insert(agent);
    const codegen::QAgent& qa = q.agents[static_cast<std::size_t>(agent - 1)];
    codegen::ref::agent(q, qa, ft.data(), fp.data(), f_ref, a_ref);
    for (int i = 0; i < 16; ++i) ASSERT_EQ(f[i], f_ref[i]) << "trial " << trial << " feature " << i;
    for (int i = 0; i < 3; ++i) ASSERT_EQ(a[i], a_ref[i]) << "trial " << trial << " action " << i;
    // The features are the agent's own network's; the actions the mean of
    // every network's, rounded as the spec says.
    std::int16_t f_own[16], a_own[3];
    codegen::ref::network(q, qa, ft.data(), fp.data(), f_own, a_own);
    std::int64_t sum[3] = {a_own[0], a_own[1], a_own[2]};
    for (const codegen::QNetwork& d : qa.draws) {
      std::int16_t fd[16], ad[3];
      codegen::ref::network(q, d, ft.data(), fp.data(), fd, ad);
      for (int i = 0; i < 3; ++i) sum[i] += ad[i];
    }
    for (int i = 0; i < 16; ++i) ASSERT_EQ(f[i], f_own[i]);
    for (int i = 0; i < 3; ++i) {
      const double mean = static_cast<double>(sum[i]) / qa.networks();
      const double rounded = std::copysign(std::floor(std::abs(mean) + 0.5), mean);
      ASSERT_EQ(a[i], static_cast<std::int16_t>(rounded)) << "trial " << trial << " action " << i;
      differs_from_own += a[i] != a_own[i] ? 1 : 0;
    }
  }
  EXPECT_EQ(agents_seen.size(), 3u);
  EXPECT_GT(differs_from_own, 10) << "the draws must move the band's actions";
}

TEST_F(EnsembleFlightCode, ThrustOfTheMeanIsWithinTheStatedBound) {
  const codegen::ErrorFigures& e = generated_->errors;
  ASSERT_EQ(e.agents.size(), 3u);
  for (const codegen::AgentErrors& a : e.agents) {
    EXPECT_LE(a.thrust_max_n, codegen::kMaxThrustErrorN) << "agent " << a.index;
    EXPECT_GT(a.thrust_max_n, 0.0) << "agent " << a.index;
  }
}

}  // namespace
}  // namespace jezero::verify
