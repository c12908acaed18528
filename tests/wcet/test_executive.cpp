// The flight executive (target/executive.hpp) with the golden tiny-random
// code: the hand-over's semantics, alone and across two threads, and the
// two tasks against direct calls of the generated steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <iterator>
#include <thread>
#include <vector>

#include "common/rng.hpp"
#include "target/executive.hpp"

namespace jezero::target {
namespace {

namespace gen = jezero::generated;

TEST(Handover, TakeSeesOnlyNewValuesAndTheLatest) {
  Handover<int> h;
  EXPECT_FALSE(h.take());
  h.back() = 7;
  h.publish();
  ASSERT_TRUE(h.take());
  EXPECT_EQ(h.front(), 7);
  EXPECT_FALSE(h.take());
  EXPECT_EQ(h.front(), 7);  // kept until the next take
  h.back() = 8;
  h.publish();
  h.back() = 9;
  h.publish();  // 8 is overwritten: the consumer wants the newest
  ASSERT_TRUE(h.take());
  EXPECT_EQ(h.front(), 9);
  EXPECT_FALSE(h.take());
}

struct Block {
  std::uint32_t seq = 0;
  std::uint32_t words[61] = {};  // all equal to seq: a torn read shows
};

TEST(Handover, TwoThreadsNeverTearAndNeverGoBack) {
  Handover<Block> h;
  constexpr std::uint32_t kLast = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint32_t s = 1; s <= kLast; ++s) {
      Block& b = h.back();
      b.seq = s;
      for (auto& w : b.words) w = s;
      h.publish();
    }
    done = true;
  });
  std::uint32_t last = 0, torn = 0, backwards = 0, seen = 0;
  for (;;) {
    const bool finished = done.load();
    if (!h.take()) {
      if (finished) break;  // every publish happened before this failed take
      continue;
    }
    const Block& b = h.front();
    for (auto w : b.words) torn += w != b.seq;
    backwards += b.seq <= last;
    last = b.seq;
    ++seen;
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(seen, 0u);
  EXPECT_EQ(last, kLast);  // the final value always arrives
}

void random_frame(Rng& rng, std::uint8_t* f) {
  for (int i = 0; i < gen::kFrameBytes; ++i) f[i] = static_cast<std::uint8_t>(rng.next() >> 56);
}

// One of each, defined statically as on the target.
Links g_links;
GncTask g_gnc(g_links);
MonitorTask g_monitor(g_links);

TEST(Executive, TasksMatchTheGeneratedStepsAndHandOver) {
  Rng rng(81);
  std::uint8_t f0[gen::kFrameBytes], f1[gen::kFrameBytes];
  random_frame(rng, f0);
  random_frame(rng, f1);
  const std::int32_t alt[2] = {100000, 1000};  // agent 1, then agent 3

  // First activation: the previous frame is the current one.
  std::memcpy(g_gnc.camera_frame(), f0, sizeof f0);
  GncCommand c1;
  g_gnc.activate(alt[0], c1);
  std::int16_t feat[gen::kFeatures], act[gen::kActions];
  EXPECT_EQ(c1.agent, gen::gnc_step(f0, f0, alt[0], feat, act));
  EXPECT_EQ(c1.agent, 1);
  EXPECT_EQ(c1.cycle, 1u);
  EXPECT_EQ(std::memcmp(c1.actions_q15, act, sizeof act), 0);
  EXPECT_FALSE(c1.decision_valid);

  // The monitor judges cycle 1's features exactly as monitor_step does.
  ASSERT_TRUE(g_monitor.activate());
  std::int16_t shap[gen::kActions * gen::kFeatures], p = 0;
  bool attack = false;
  EXPECT_EQ(gen::monitor_step(1, feat, nullptr, shap, &p, &attack), 0);
  EXPECT_EQ(g_monitor.last().cycle, 1u);
  EXPECT_EQ(g_monitor.last().p_attack_q15, p);
  // The fixture does not average (kAlarmWeightQ15 = 32768): the average is P.
  EXPECT_EQ(g_monitor.last().p_average_q15, p);
  EXPECT_EQ(g_monitor.last().attack, attack);
  EXPECT_EQ(std::memcmp(g_monitor.last().shap, shap, sizeof shap), 0);
  EXPECT_FALSE(g_monitor.activate());  // nothing new
  EXPECT_EQ(g_monitor.idle(), 1u);

  // Second activation: f1 now, f0 before it; last cycle's decision arrives.
  std::memcpy(g_gnc.camera_frame(), f1, sizeof f1);
  GncCommand c2;
  g_gnc.activate(alt[1], c2);
  EXPECT_EQ(c2.agent, gen::gnc_step(f1, f0, alt[1], feat, act));
  EXPECT_EQ(c2.agent, 3);
  EXPECT_EQ(std::memcmp(c2.actions_q15, act, sizeof act), 0);
  EXPECT_TRUE(c2.decision_valid);
  EXPECT_EQ(c2.decision_age, 1u);
  EXPECT_EQ(c2.p_attack_q15, p);

  // The GNC task runs on while the monitor is stopped: it never waits, and
  // the monitor then judges only the newest features and counts the rest.
  GncCommand c3;
  g_gnc.activate(alt[1], c3);
  g_gnc.activate(alt[1], c3);
  EXPECT_EQ(c3.cycle, 4u);
  EXPECT_EQ(c3.decision_age, 3u);  // still cycle 1's decision
  ASSERT_TRUE(g_monitor.activate());
  EXPECT_EQ(g_monitor.last().cycle, 4u);
  EXPECT_EQ(g_monitor.skipped(), 2u);  // cycles 2 and 3
  EXPECT_EQ(g_monitor.judged(), 2u);
}

TEST(Executive, EachAgentGetsTheFrameItsGapAsksFor) {
  // The golden fixture pairs frames as the shipped scenario does: agent 1 G
  // periods apart, agent 3 G3 < G; the ring holds G + 1.
  constexpr int G = gen::kFrameGapSteps[0];
  constexpr int G3 = gen::kFrameGapSteps[2];
  static_assert(G > 2 && G3 >= 1 && G3 < G && gen::kFrameHistory == G + 1);
  Rng rng(82);
  constexpr int kFrames = 2 * G + 10;
  static std::uint8_t f[kFrames][gen::kFrameBytes];
  for (auto& fr : f) random_frame(rng, fr);
  const std::int32_t high = 100000, low = 1000;  // agent 1, agent 3
  g_gnc.restart();
  std::int16_t feat[gen::kFeatures], act[gen::kActions];
  // The features the task handed to the monitor (more telling than the
  // tiny random head's actions, which saturate).
  auto handed_over = [] {
    EXPECT_TRUE(g_links.features.take());
    return g_links.features.front();
  };
  for (int i = 0; i < kFrames; ++i) {
    const bool agent1 = i < G + 10;  // past a full ring, then agent 3
    const std::int32_t alt = agent1 ? high : low;
    // Before G frames exist agent 1 gets the oldest one, the first.
    const int prev = agent1 ? std::max(0, i - G) : i - G3;
    std::memcpy(g_gnc.camera_frame(), f[i], gen::kFrameBytes);
    GncCommand c;
    g_gnc.activate(alt, c);
    const FeaturesMessage msg = handed_over();
    EXPECT_EQ(c.agent, gen::gnc_step(f[i], f[prev], alt, feat, act)) << i;
    EXPECT_EQ(std::memcmp(c.actions_q15, act, sizeof act), 0) << "activation " << i;
    EXPECT_EQ(std::memcmp(msg.features, feat, sizeof feat), 0) << "activation " << i;
    // Another frame of the ring would give other features.
    const int other = agent1 ? std::max(0, i - G + 1) : i - G3 + 1;
    if (other != prev) {
      gen::gnc_step(f[i], f[other], alt, feat, act);
      EXPECT_NE(std::memcmp(msg.features, feat, sizeof feat), 0) << "activation " << i;
    }
  }
  g_gnc.restart();  // a new descent: the first frame is its own predecessor
  std::memcpy(g_gnc.camera_frame(), f[5], gen::kFrameBytes);
  GncCommand c;
  g_gnc.activate(high, c);
  gen::gnc_step(f[5], f[5], high, feat, act);
  EXPECT_EQ(std::memcmp(handed_over().features, feat, sizeof feat), 0);
}

// The alarm average: a = a + round((p - a) w, 15) from a = p, never past p;
// w = 32768 is each frame's own P; reset() starts a new descent.
TEST(AlarmFilter, AveragesTowardsEachFrameAndNeverPassesIt) {
  AlarmFilter f;
  EXPECT_EQ(f.update(30000, 16384), 30000);  // the first frame
  EXPECT_EQ(f.update(0, 16384), 15000);
  EXPECT_EQ(f.update(1, 16384), 7501);  // (1 - 15000) / 2 = -7499.5, half up: -7499
  EXPECT_EQ(f.update(32767, 1), 7502);  // the least weight still moves it, rounded
  EXPECT_EQ(f.update(9, 32768), 9);     // full weight: the frame's own P
  f.reset();
  EXPECT_EQ(f.update(123, 100), 123);
  Rng rng(5);
  AlarmFilter g;
  std::int16_t a = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto p = static_cast<std::int16_t>(rng.uniform() * 32767.0);
    const auto w = static_cast<std::int32_t>(1 + rng.uniform() * 32767.0);
    const std::int16_t before = a;
    a = g.update(p, w);
    if (i == 0) continue;
    EXPECT_GE(a, std::min(before, p));
    EXPECT_LE(a, std::max(before, p));
  }
}

// The persistence check: an attack once k of the last n verdicts were above
// the threshold, forgotten after n frames below it; 1 of 1 is each frame's
// own; reset() starts a new descent with no history.
TEST(AlarmPersistence, DeclaresAnAttackOnKOfTheLastNFrames) {
  AlarmPersistence p;
  const bool above[] = {true, false, true, true, false, false, false, true};
  const bool two_of_three[] = {false, false, true, true, true, false, false, false};
  for (std::size_t i = 0; i < std::size(above); ++i)
    EXPECT_EQ(p.update(above[i], 2, 3), two_of_three[i]) << "frame " << i;
  p.reset();
  EXPECT_FALSE(p.update(true, 2, 3));  // no history from the descent before
  AlarmPersistence one;
  for (const bool a : above) EXPECT_EQ(one.update(a, 1, 1), a);
  // The longest window: 16 frames above, then 15 below still hold 1 of 16.
  AlarmPersistence longest;
  for (int i = 0; i < 16; ++i) EXPECT_EQ(longest.update(true, 16, 16), i == 15);
  for (int i = 0; i < 15; ++i) EXPECT_TRUE(longest.update(false, 1, 16)) << i;
  EXPECT_FALSE(longest.update(false, 1, 16));
  // Against a plain count over the last n, on random verdicts and rules.
  Rng rng(9);
  for (int rule = 0; rule < 50; ++rule) {
    const int n = 1 + static_cast<int>(rng.uniform() * 15.999);
    const int k = 1 + static_cast<int>(rng.uniform() * (n - 0.001));
    AlarmPersistence q;
    std::vector<bool> seen;
    for (int i = 0; i < 200; ++i) {
      seen.push_back(rng.uniform() < 0.4);
      int count = 0;
      for (std::size_t j = seen.size() > static_cast<std::size_t>(n) ? seen.size() - n : 0;
           j < seen.size(); ++j)
        count += seen[j] ? 1 : 0;
      ASSERT_EQ(q.update(seen.back(), k, n), count >= k) << k << " of " << n << ", frame " << i;
    }
  }
}

}  // namespace
}  // namespace jezero::target
