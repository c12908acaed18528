#include "sim/scenario.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/sha256.hpp"
#include "scenario_fixture.hpp"

namespace jezero::sim {
namespace {
using ::testing::HasSubstr;
using namespace jezero::sim::testing;

TEST(Scenario, ShippedFileHoldsParametersMd) {
  const Scenario s = shipped_scenario();
  EXPECT_DOUBLE_EQ(s.lander.wet_mass_kg, 1905.0);
  EXPECT_DOUBLE_EQ(s.lander.dry_mass_kg, 1505.0);
  EXPECT_DOUBLE_EQ(s.lander.thrust_z_max_n, 13258.0);
  EXPECT_EQ(s.lander.cd_mach.size(), 5u);
  EXPECT_DOUBLE_EQ(s.camera.focal_length_mm, 35.0);
  EXPECT_EQ(s.camera.image_px, 24);
  EXPECT_DOUBLE_EQ(s.initial.vz_mps.lo, -50.0);
  EXPECT_DOUBLE_EQ(s.reward.lost, -100.0);
  EXPECT_EQ(s.sha256, sha256_file_hex(shipped_scenario_path()));
  EXPECT_TRUE(std::filesystem::exists(s.atmosphere.table));
}

// Loads a variant of the shipped scenario and returns the error text.
std::string error_of(const std::string& from, const std::string& to) {
  const auto p = write_temp("variant.toml", shipped_with(from, to));
  try {
    load_scenario(p);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    return e.what();
  }
  ADD_FAILURE() << "no error for replacing '" << from << "' by '" << to << "'";
  return "";
}

TEST(Scenario, MalformedTomlNamesLine) {
  EXPECT_THAT(error_of("isp_s = 225.0", "isp_s = = 225.0"), HasSubstr("malformed TOML at line"));
}

TEST(Scenario, UnknownKeyRefused) {
  EXPECT_THAT(error_of("isp_s = 225.0", "isp_s = 225.0\nips_s = 3.0"),
              HasSubstr("'lander.ips_s': unknown key"));
}

TEST(Scenario, UnknownSectionRefused) {
  EXPECT_THAT(error_of("[sac]", "[sacc]"), HasSubstr("'sacc': unknown section"));
}

TEST(Scenario, OutOfRangeNamesKeyAndRange) {
  const std::string e = error_of("gamma = 0.99", "gamma = 1.5");
  EXPECT_THAT(e, HasSubstr("'sac.gamma'"));
  EXPECT_THAT(e, HasSubstr("expected a value in [0, 1], got 1.5"));
}

TEST(Scenario, WrongTypeRefused) {
  EXPECT_THAT(error_of("image_px = 24", "image_px = \"24\""),
              HasSubstr("'camera.image_px': expected an integer in [4, 512], got a string"));
  EXPECT_THAT(error_of("image_px = 24", "image_px = 24.5"), HasSubstr("got a float"));
}

TEST(Scenario, MissingKeyRefused) {
  EXPECT_THAT(error_of("drag_area_m2 = 7.07", ""), HasSubstr("'lander.drag_area_m2': missing key"));
}

TEST(Scenario, InconsistentValuesRefused) {
  EXPECT_THAT(error_of("dry_mass_kg = 1505.0", "dry_mass_kg = 2000.0"),
              HasSubstr("expected less than wet_mass_kg"));
  EXPECT_THAT(
      error_of("cd_mach = [0.0, 0.5, 0.8, 1.0, 1.2]", "cd_mach = [0.0, 0.8, 0.5, 1.0, 1.2]"),
      HasSubstr("strictly increasing"));
  EXPECT_THAT(error_of("z_m = [1000.0, 1500.0]", "z_m = [1500.0, 1000.0]"),
              HasSubstr("low <= high"));
}

TEST(Scenario, FrameGapIsOnePerAgentWithinTheExecutivesRing) {
  const Scenario s = shipped_scenario();
  // The view moves fewer pixels per period the higher the lander flies, so
  // the higher bands pair frames further apart (docs/training.md).
  const auto& g = s.episode.frame_gap_steps;
  EXPECT_GT(g[0], g[1]);
  EXPECT_GT(g[1], g[2]);
  EXPECT_GE(g[2], 1);
  const std::string key = "frame_gap_steps = [" + std::to_string(g[0]) + ", " +
                          std::to_string(g[1]) + ", " + std::to_string(g[2]) + "]";
  EXPECT_THAT(error_of(key, "frame_gap_steps = [0, 1, 1]"),
              HasSubstr("'episode.frame_gap_steps[0]': expected a value in [1, 50], got 0"));
  EXPECT_THAT(error_of(key, "frame_gap_steps = [51, 1, 1]"),
              HasSubstr("'episode.frame_gap_steps[0]': expected a value in [1, 50], got 51"));
  EXPECT_THAT(error_of(key, "frame_gap_steps = [2, 1]"), HasSubstr("'episode.frame_gap_steps'"));
  EXPECT_THAT(error_of(key, "frame_gap_steps = [2.5, 1, 1]"), HasSubstr("integers"));
}

// A scenario written before DAgger and the random pairs were set per agent
// is refused by name, not read as one value for every band.
TEST(Scenario, PerAgentTrainingKeysRefuseOneValue) {
  const Scenario s = shipped_scenario();
  const auto list = [](const auto& v) {
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + std::to_string(v[i]);
    return t + "]";
  };
  EXPECT_THAT(error_of("dagger_rounds = " + list(s.train.dagger_rounds), "dagger_rounds = 3"),
              HasSubstr("'train.dagger_rounds': expected an array of 3 numbers"));
  EXPECT_THAT(error_of("bc_updates = " + list(s.train.bc_updates), "bc_updates = 3000"),
              HasSubstr("'train.bc_updates': expected an array of 3 numbers"));
  EXPECT_THAT(
      error_of("dagger_episodes = " + list(s.train.dagger_episodes), "dagger_episodes = [1, 2]"),
      HasSubstr("'train.dagger_episodes'"));
  EXPECT_THAT(error_of("random_pair_view_widths = [", "random_pair_view_widths = [-1.0, "),
              HasSubstr("'train.random_pair_view_widths': expected an array of 3 numbers in [0, "
                        "1000], got 4 elements"));
  EXPECT_THAT(error_of("random_pair_descent_mps = [", "random_pair_descent_mps = 5.0 #"),
              HasSubstr("'train.random_pair_descent_mps'"));
}

TEST(Scenario, EstimatorLateralPositionNamesTheBadEntry) {
  const std::string key = "estimator_lateral_position = [\"scaled\", \"scaled\", \"scaled\"]";
  EXPECT_THAT(error_of(key, "estimator_lateral_position = [\"scaled\", \"pixels\", \"view\"]"),
              HasSubstr("'train.estimator_lateral_position[1]': expected one of \"scaled\", "
                        "\"view\", got \"pixels\""));
  EXPECT_THAT(error_of(key, "estimator_lateral_position = [\"view\"]"),
              HasSubstr("'train.estimator_lateral_position': expected an array of 3 strings"));
  EXPECT_THAT(error_of(key, "estimator_lateral_position = [1, 2, 3]"),
              HasSubstr("'train.estimator_lateral_position[0]': expected a string"));
}

TEST(Scenario, HandOverJudgeIsLandingOrView) {
  EXPECT_EQ(shipped_scenario().train.handover_judged_by, "landing");
  EXPECT_THAT(error_of("handover_judged_by = \"landing\"", "handover_judged_by = \"fuel\""),
              HasSubstr("'train.handover_judged_by': expected \"view\" or \"landing\", got "
                        "\"fuel\""));
}

TEST(Scenario, DetectorInputNamesWhatItReads) {
  const std::string key = "input = \"shap\"";
  EXPECT_THAT(error_of(key, "input = \"pixels\""),
              HasSubstr("'detector.input': expected \"shap\" or \"shap_and_change\", got "
                        "\"pixels\""));
  EXPECT_EQ(shipped_scenario().detector.input, "shap");
  EXPECT_EQ(shipped_scenario().detector.threshold_negatives, "each_kind");
  EXPECT_THAT(error_of("threshold_negatives = \"each_kind\"", "threshold_negatives = \"all\""),
              HasSubstr("'detector.threshold_negatives': expected \"pooled\" or \"each_kind\""));
}

TEST(Scenario, RecoveryVisionGainIsAShareOrZero) {
  EXPECT_DOUBLE_EQ(shipped_scenario().detector.recovery_vision_gain, 0.1);
  const std::string key = "recovery_vision_gain = 0.1";
  EXPECT_THAT(error_of(key, "recovery_vision_gain = 1.2"),
              HasSubstr("'detector.recovery_vision_gain': expected a value in [0, 1], got 1.2"));
  EXPECT_THAT(error_of(key, ""), HasSubstr("'detector.recovery_vision_gain': missing key"));
}

TEST(Scenario, AlarmKOfNIsTwoIntegersWithKAtMostN) {
  const auto& d = shipped_scenario().detector;
  EXPECT_EQ(d.alarm_at_least, 1);
  EXPECT_EQ(d.alarm_of_last, 1);
  const std::string key = "alarm_k_of_n = [1, 1]";
  EXPECT_THAT(error_of(key, "alarm_k_of_n = [3, 2]"),
              HasSubstr("'detector.alarm_k_of_n': expected [k, n] with k <= n, got [3, 2]"));
  EXPECT_THAT(error_of(key, "alarm_k_of_n = [2, 17]"),
              HasSubstr("'detector.alarm_k_of_n[1]': expected a value in [1, 16], got 17"));
  EXPECT_THAT(error_of(key, "alarm_k_of_n = 2"), HasSubstr("'detector.alarm_k_of_n'"));
  EXPECT_THAT(error_of(key, ""), HasSubstr("'detector.alarm_k_of_n': missing key"));
}

TEST(Scenario, MissingFileNamesIt) {
  try {
    load_scenario("/nonexistent/scenario.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scenario.toml"));
  }
}

}  // namespace
}  // namespace jezero::sim
