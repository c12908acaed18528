// The generated code (golden files of the tiny fixture, compiled with the
// flight flags) against the integer reference interpreter, bit for bit, on
// 10 000 inputs per network: random, saturating extremes and inputs built to
// hit the rescale rule's x == x0 path. The first mismatch prints its index
// and input.
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <vector>

#include "codegen/reference.hpp"
#include "jezero_flight.hpp"
#include "tests/codegen/fixture.hpp"

namespace jezero::codegen {
namespace {

namespace gen = jezero::generated;
constexpr int kInputs = 10000;

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  std::int16_t i16() {
    return static_cast<std::int16_t>(static_cast<int>(next() & 0xFFFF) - 32768);
  }
};

template <class T>
std::string dump(const T* v, int n) {
  std::ostringstream o;
  for (int i = 0; i < n; ++i) o << (i ? " " : "") << static_cast<int>(v[i]);
  return o.str();
}

// Frame kinds cycle: random bytes, all 0, all 255, 0/255 checkerboard, a
// smooth synthetic frame, and random bytes in the top quarter only.
void make_frame(Rng& r, int kind, std::vector<std::uint8_t>& f) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto rnd = static_cast<std::uint8_t>(r.next() & 255);
    switch (kind) {
      case 1:
        f[i] = 0;
        break;
      case 2:
        f[i] = 255;
        break;
      case 3:
        f[i] = ((i / 3) % 2) ? 255 : 0;
        break;
      case 4:
        f[i] = static_cast<std::uint8_t>(rnd > 127 ? 255 : rnd / 2);
        break;
      default:
        f[i] = rnd;
        break;
    }
  }
}

TEST(BitExact, AgentsViaGncStep) {
  const QFlight& q = testing::tiny().quantised.q;
  ASSERT_EQ(gen::kFeatures, q.features);
  ASSERT_EQ(gen::kFrameBytes, q.px * q.px * 3);
  const std::int32_t altitude[3] = {150000, 10000, 500};  // cm, one per band
  Rng r{0x9E3779B97F4A7C15ULL};
  std::vector<std::uint8_t> ft(static_cast<std::size_t>(gen::kFrameBytes)), fp(ft.size());
  std::int16_t f_gen[gen::kFeatures], a_gen[gen::kActions], f_ref[gen::kFeatures],
      a_ref[gen::kActions];
  for (std::size_t k = 0; k < q.agents.size(); ++k) {
    for (int n = 0; n < kInputs; ++n) {
      make_frame(r, n % 6, ft);
      make_frame(r, (n / 6) % 6, fp);
      const std::int32_t agent = gen::gnc_step(ft.data(), fp.data(), altitude[k], f_gen, a_gen);
      ASSERT_EQ(agent, q.agents[k].index);
      ref::agent(q, q.agents[k], ft.data(), fp.data(), f_ref, a_ref);
      bool same = true;
      for (int i = 0; i < gen::kFeatures; ++i) same = same && f_gen[i] == f_ref[i];
      for (int i = 0; i < gen::kActions; ++i) same = same && a_gen[i] == a_ref[i];
      ASSERT_TRUE(same) << "agent " << agent << " input " << n << "\nframe_t "
                        << dump(ft.data(), gen::kFrameBytes) << "\nframe_prev "
                        << dump(fp.data(), gen::kFrameBytes) << "\nfeatures gen "
                        << dump(f_gen, gen::kFeatures) << "\nfeatures ref "
                        << dump(f_ref, gen::kFeatures) << "\nactions gen "
                        << dump(a_gen, gen::kActions) << " ref " << dump(a_ref, gen::kActions);
    }
  }
}

TEST(BitExact, ShapPerAgent) {
  const QFlight& q = testing::tiny().quantised.q;
  Rng r{12345};
  std::int16_t x[gen::kFeatures], s_gen[gen::kActions * gen::kFeatures],
      s_ref[gen::kActions * gen::kFeatures];
  for (std::size_t k = 0; k < q.agents.size(); ++k) {
    const auto& bg = q.agents[k].bg_features;
    for (int n = 0; n < kInputs; ++n) {
      const int kind = n % 5;
      for (int i = 0; i < gen::kFeatures; ++i) {
        const std::int16_t b =
            bg[static_cast<std::size_t>((n % q.agents[k].background) * q.features + i)];
        x[i] = kind == 0   ? r.i16()
               : kind == 1 ? static_cast<std::int16_t>(i % 2 ? 32767 : -32768)
               : kind == 2 ? b  // x == a background sample: every dx == 0 for it
               : kind == 3 ? static_cast<std::int16_t>(b + static_cast<int>(r.next() % 5) - 2)
                           : static_cast<std::int16_t>(static_cast<int>(r.next() % 4001) - 2000);
      }
      ASSERT_EQ(gen::shap_step(q.agents[k].index, x, s_gen), 0);
      ref::shap(q, q.agents[k], x, s_ref);
      for (int i = 0; i < gen::kActions * gen::kFeatures; ++i)
        ASSERT_EQ(s_gen[i], s_ref[i]) << "agent " << k + 1 << " input " << n << " value " << i
                                      << "\nfeatures " << dump(x, gen::kFeatures);
    }
  }
}

TEST(BitExact, Detector) {
  const QFlight& q = testing::tiny().quantised.q;
  Rng r{777};
  constexpr int N = gen::kActions * gen::kFeatures;
  std::int16_t s[N], last[N] = {};
  for (int n = 0; n < kInputs; ++n) {
    const int kind = n % 4;
    for (int i = 0; i < N; ++i)
      s[i] = kind == 0   ? r.i16()
             : kind == 1 ? static_cast<std::int16_t>(i % 3 ? 32767 : -32768)
             : kind == 2 ? static_cast<std::int16_t>(static_cast<int>(r.next() % 201) - 100)
                         : static_cast<std::int16_t>((n & 1) ? 32767 : -32768);
    for (int agent = 1; agent <= gen::kAgents; ++agent) {
      // No step before, and the input before as the step before (the
      // extremes' changes saturate).
      for (const std::int16_t* before :
           {static_cast<const std::int16_t*>(nullptr), static_cast<const std::int16_t*>(last)}) {
        bool attack_ref = false;
        const std::int16_t p_ref = ref::detector(q, agent, s, before, &attack_ref);
        ASSERT_EQ(gen::detector_step(agent, s, before), p_ref)
            << "agent " << agent << " input " << n << (before ? " after the one before" : "")
            << "\nshap " << dump(s, N);
        ASSERT_EQ(p_ref > gen::kAttackThresholdQ15[agent - 1], attack_ref);
      }
    }
    std::copy(s, s + N, last);
  }
  bool attack = true;
  EXPECT_EQ(ref::detector(q, 0, s, last, &attack), 0);
  EXPECT_FALSE(attack);
  EXPECT_EQ(gen::detector_step(0, s, last), 0);
  EXPECT_EQ(gen::detector_step(gen::kAgents + 1, s, nullptr), 0);
}

// The fixture's detectors read the change since the step before: the step
// before changes P, no step before is a change of zero (as against itself),
// and the change saturates at int16.
TEST(BitExact, DetectorReadsTheChange) {
  const QFlight& q = testing::tiny().quantised.q;
  ASSERT_TRUE(q.detector_reads_change);
  ASSERT_TRUE(gen::kDetectorReadsChange);
  ASSERT_EQ(gen::kDetectorSteps, 2 * gen::kActions);
  constexpr int N = gen::kActions * gen::kFeatures;
  Rng r{99};
  std::int16_t s[N], before[N], lo[N], hi[N];
  int differ = 0;
  for (int n = 0; n < 32; ++n) {
    for (int i = 0; i < N; ++i) {
      s[i] = static_cast<std::int16_t>(static_cast<int>(r.next() % 4001) - 2000);
      before[i] = static_cast<std::int16_t>(static_cast<int>(r.next() % 4001) - 2000);
    }
    differ += gen::detector_step(1, s, before) != gen::detector_step(1, s, nullptr) ? 1 : 0;
    EXPECT_EQ(gen::detector_step(1, s, s), gen::detector_step(1, s, nullptr));
  }
  // The tiny random detector's P often sits at a table's end; a quarter of
  // the pairs move it.
  EXPECT_GE(differ, 8);
  for (int i = 0; i < N; ++i) {
    hi[i] = 32767;
    lo[i] = -32768;
  }
  const std::vector<std::int16_t> rows = ref::detector_rows(q, hi, lo);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(2 * N));
  EXPECT_EQ(rows[N], 32767);  // 32767 - (-32768) saturates
  EXPECT_EQ(ref::detector_rows(q, lo, hi)[N], -32768);
  EXPECT_EQ(ref::detector_rows(q, hi, nullptr)[N], 0);
  bool attack = false;
  EXPECT_EQ(gen::detector_step(2, hi, lo), ref::detector(q, 2, hi, lo, &attack));
}

// The fixture's detectors are one per agent: each agent's decision is its
// own detector's, and they differ.
TEST(BitExact, EachAgentHasItsOwnDetector) {
  const QFlight& q = testing::tiny().quantised.q;
  ASSERT_EQ(q.detectors.size(), q.agents.size());
  Rng r{4242};
  constexpr int N = gen::kActions * gen::kFeatures;
  std::int16_t s[N];
  int differ = 0;
  for (int n = 0; n < 32; ++n) {
    for (int i = 0; i < N; ++i)
      s[i] = static_cast<std::int16_t>(static_cast<int>(r.next() % 4001) - 2000);
    differ += gen::detector_step(1, s, nullptr) != gen::detector_step(2, s, nullptr) ? 1 : 0;
  }
  EXPECT_GT(differ, 16);
}

TEST(BitExact, MonitorStepAndAgentSwitch) {
  const QFlight& q = testing::tiny().quantised.q;
  for (std::int32_t cm : {INT32_MIN, -1, 0, 2999, 3000, 39999, 40000, INT32_MAX})
    EXPECT_EQ(gen::select_agent(cm), ref::select_agent(q, cm)) << cm;
  EXPECT_EQ(gen::select_agent(2999), 3);
  EXPECT_EQ(gen::select_agent(3000), 2);
  EXPECT_EQ(gen::select_agent(40000), 1);
  std::int16_t x[gen::kFeatures] = {}, shap[gen::kActions * gen::kFeatures],
               ref_shap[gen::kActions * gen::kFeatures];
  for (int i = 0; i < gen::kFeatures; ++i) x[i] = static_cast<std::int16_t>(1000 * i - 7000);
  std::int16_t p = 0;
  bool attack = false;
  std::int16_t before[gen::kActions * gen::kFeatures];
  for (int i = 0; i < gen::kActions * gen::kFeatures; ++i)
    before[i] = static_cast<std::int16_t>(300 * i - 4000);
  ref::shap(q, q.agents[1], x, ref_shap);
  for (const std::int16_t* b :
       {static_cast<const std::int16_t*>(nullptr), static_cast<const std::int16_t*>(before)}) {
    ASSERT_EQ(gen::monitor_step(2, x, b, shap, &p, &attack), 0);
    bool ref_attack = false;
    EXPECT_EQ(p, ref::detector(q, 2, ref_shap, b, &ref_attack));
    EXPECT_EQ(attack, ref_attack);
  }
  EXPECT_EQ(gen::monitor_step(4, x, before, shap, &p, &attack), gen::kErrBadAgent);
  EXPECT_EQ(shap[0], 0);
  EXPECT_FALSE(attack);
}

}  // namespace
}  // namespace jezero::codegen
