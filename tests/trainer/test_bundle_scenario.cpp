// A bundle flies only on a scenario that pairs its frames as it was trained.
#include "trainer/bundle_scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/input_error.hpp"
#include "sac_fixture.hpp"

namespace jezero::trainer {
namespace {

TEST(BundleScenario, FrameGapsMustMatchTheScenarios) {
  const sim::Scenario sc =
      sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  const auto& g = sc.episode.frame_gap_steps;
  const nn::Bundle same = nn::make_random_bundle(testing::tiny_arch(), 3, 3, 4, {g[0], g[1], g[2]});
  EXPECT_NO_THROW(check_frame_gaps(same, "models/x", sc));
  const nn::Bundle other =
      nn::make_random_bundle(testing::tiny_arch(), 3, 3, 4, {g[0] + 1, g[1], g[2]});
  try {
    check_frame_gaps(other, "models/x", sc);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "models/x/manifest.json");
    EXPECT_EQ(e.field(), "agents[0].frame_gap_steps");
    EXPECT_NE(std::string(e.what()).find(sc.file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace jezero::trainer
