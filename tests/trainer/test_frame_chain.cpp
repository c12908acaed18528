// FrameChain: the stored ids of a segment always name the frames the
// environment paired, whatever the gap, from a reset or a mid-descent entry.
#include "trainer/frame_chain.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

#include "sim/terrain.hpp"
#include "trainer/frame_set.hpp"

namespace jezero::trainer {
namespace {

bool same(const FrameSet& fs, std::int32_t id, const cv::Mat& m) {
  return std::memcmp(fs.frame(id), m.ptr<std::uint8_t>(),
                     static_cast<std::size_t>(fs.frame_bytes)) == 0;
}

TEST(FrameChain, IdsNameTheEnvironmentsPairFromResetAndFromAnEntry) {
  sim::Scenario sc = sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  sc.episode.frame_gap_steps = {4, 1, 1};
  sim::LandingEnv env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc)));
  sim::LanderState s;
  s.p_m = {150.0, -80.0, 700.0};
  s.v_mps = {15.0, -10.0, -35.0};
  s.mass_kg = sc.lander.wet_mass_kg;
  env.reset_to(s, s.v_mps.norm());

  FrameSet fs(sc.camera.image_px, 1);
  auto add = [&](const std::uint8_t* b) { return fs.add_frame(b); };
  FrameChain<std::int32_t> from_reset, entered;
  from_reset.enter(env, add);
  EXPECT_EQ(fs.frame_count(), 1);  // after a reset I_t is its own predecessor
  EXPECT_EQ(from_reset.previous(), from_reset.current());
  int distinct = 0;
  for (int t = 1; t <= 9; ++t) {
    env.step_thrust({0.0, 0.0, 0.6 * sc.lander.thrust_z_max_n});
    const std::int32_t id = fs.add_frame(env.observation().current.ptr<std::uint8_t>());
    EXPECT_TRUE(same(fs, from_reset.previous_after(env), env.observation().previous)) << t;
    from_reset.push(id, env);
    if (t == 6)
      entered.enter(env, add);  // a segment opened mid-descent: 4 frames back
    else if (t > 6)
      entered.push(fs.add_frame(env.observation().current.ptr<std::uint8_t>()), env);
    for (const auto* c : {&from_reset, &entered}) {
      if (c == &entered && t < 6) continue;
      EXPECT_TRUE(same(fs, c->current(), env.observation().current)) << t;
      EXPECT_TRUE(same(fs, c->previous(), env.observation().previous)) << t;
    }
    distinct += !same(fs, from_reset.previous(), env.observation().current);
  }
  EXPECT_GT(distinct, 5);  // the frames differ, so the checks above mean something
}

}  // namespace
}  // namespace jezero::trainer
