// Float against fixed point, on the calibration frames: action error in
// newtons and SHAP error within the bounds the report states, for the tiny
// fixture and (fewer frames) the default-size random bundle; and the range
// analysis holds (every accumulator proved, nothing saturated in the convs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "codegen/reference.hpp"
#include "nn/bundle.hpp"
#include "nn/deepshap.hpp"
#include "target/fixed.hpp"
#include "tests/codegen/fixture.hpp"

namespace jezero::codegen {
namespace {

void expect_within_bounds(const ErrorFigures& e) {
  for (const AgentErrors& a : e.agents) {
    EXPECT_GT(a.frames, 0);
    EXPECT_GT(a.shap_frames, 0);
    EXPECT_LE(a.thrust_max_n, kMaxThrustErrorN) << "agent " << a.index;
    EXPECT_LE(a.thrust_mean_n, kMeanThrustErrorN) << "agent " << a.index;
    EXPECT_LE(a.shap_max, a.shap_bound)
        << "agent " << a.index << " (relative " << a.shap_rel() << ")";
    EXPECT_LE(a.p_attack_max, kMaxAttackProbError) << "agent " << a.index;
    // Per frame the total is at most the sum of its two parts.
    EXPECT_LE(a.p_attack_max, a.p_attack_from_shap_max + a.p_attack_detector_own_max + 1e-12);
    EXPECT_LE(a.shap_max, a.shap_from_features_max + a.shap_own_max + 1e-12);
  }
  EXPECT_TRUE(over_bounds(e).empty());
}

TEST(Errors, FiguresOverTheirBoundsAreNamed) {
  ErrorFigures e;
  AgentErrors a;
  a.index = 3;
  a.thrust_max_n = kMaxThrustErrorN / 2;
  a.p_attack_max = kMaxAttackProbError + 0.0027;
  a.shap_bound = 0.1;
  a.shap_max = 0.05;
  e.agents.push_back(a);
  const std::vector<std::string> over = over_bounds(e);
  ASSERT_EQ(over.size(), 1U);
  EXPECT_EQ(over[0], "agent 3: max P(attack) error 0.0227 > 0.02");
}

TEST(Errors, TinyFixtureWithinStatedBounds) {
  const Generated& g = testing::tiny();
  expect_within_bounds(g.errors);
  EXPECT_NE(g.emitted.files.at("report.md").find("max thrust err"), std::string::npos);
}

TEST(Errors, DefaultSizeRandomBundleWithinStatedBounds) {
  nn::ArchSpec arch;  // the paper's sizes
  const nn::Bundle b = nn::make_random_bundle(arch, 3, 3, 32);
  const Calibration cal = synthetic_calibration(arch.image_px, 6, 5);
  QuantiseOptions opt;
  opt.shap_frames = 4;
  const Generated g = generate(b, cal.frames, cal.note, opt);
  expect_within_bounds(g.errors);
  // The rescale from the wide pre-activations: SHAP within 3 % of each agent's
  // largest |SHAP| (it was 35 % from the int16 activations).
  for (const AgentErrors& a : g.errors.agents)
    EXPECT_LE(a.shap_rel(), kMaxShapErrorRel) << "agent " << a.index;
  for (const AgentErrors& a : g.errors.agents)
    std::printf(
        "default-size random bundle, agent %d: max thrust error %.3g N (mean %.3g), SHAP %.3g of "
        "%.3g (%.2f %%)\n",
        a.index, a.thrust_max_n, a.thrust_mean_n, a.shap_max, a.shap_scale, 100 * a.shap_rel());
  // The emitter sizes the arena below the naive sum of the buffers.
  EXPECT_LT(g.emitted.gnc.words, g.emitted.gnc.naive_words);
  // make_random_bundle stores its backgrounds on the grid: a features format
  // at least that fine holds them exactly.
  for (const QAgent& a : g.quantised.q.agents) {
    ASSERT_GE(a.extractor.back().out_frac, nn::kBackgroundGridBits) << "agent " << a.index;
    EXPECT_EQ(a.bg_rounding_max, 0.0) << "agent " << a.index;
  }
}

// The bundle's per-detector thresholds and alarm average reach the flight
// constants at Q15, each agent its own detector's threshold.
TEST(Errors, ThresholdsAndAlarmWeightAtQ15) {
  nn::ArchSpec arch;
  nn::Bundle b = nn::make_random_bundle(arch, 4, 3, 8, {}, true);
  b.detectors[0].threshold = 0.9;
  b.detectors[2].threshold = 0.25;
  b.alarm_average_weight = 0.7;
  const Calibration cal = synthetic_calibration(arch.image_px, 2, 7);
  QuantiseOptions opt;
  opt.shap_frames = 1;
  const QFlight q = quantise(b, cal.frames, opt).q;
  EXPECT_EQ(q.detector_of(q.agents[0]).attack_threshold_q15, 29491);  // round(0.9 * 2^15)
  EXPECT_EQ(q.detector_of(q.agents[1]).attack_threshold_q15, 16384);
  EXPECT_EQ(q.detector_of(q.agents[2]).attack_threshold_q15, 8192);
  EXPECT_EQ(q.alarm_weight_q15, 22938);  // round(0.7 * 2^15)
}

// 1000 equal weights are 65.536 LSB each: cumulative rounding makes them 65
// or 66, none negative, summing to 65536, every partial sum within half an
// LSB of the exact one (the rule before put -398 on sample 0).
TEST(Errors, BackgroundWeightsRoundCumulatively) {
  nn::ArchSpec arch;
  const nn::Bundle b = nn::make_random_bundle(arch, 4, 1, 1000);
  const Calibration cal = synthetic_calibration(arch.image_px, 2, 7);
  QuantiseOptions opt;
  opt.shap_frames = 1;
  const Quantised qz = quantise(b, cal.frames, opt);
  const std::vector<std::int32_t>& w = qz.q.agents.at(0).bg_weights_q16;
  ASSERT_EQ(w.size(), 1000U);
  std::int64_t sum = 0;
  for (std::size_t j = 0; j < w.size(); ++j) {
    EXPECT_TRUE(w[j] == 65 || w[j] == 66) << "sample " << j << ": " << w[j];
    sum += w[j];
    EXPECT_LE(std::abs(static_cast<double>(sum) - 65536.0 * static_cast<double>(j + 1) / 1000.0),
              0.5 + 1e-9)
        << "after sample " << j;
  }
  EXPECT_EQ(sum, 65536);
}

// A background off the grid (a bundle of before it) rounds, by at most
// half an LSB of the features format, and the report says so.
TEST(Errors, OffGridBackgroundIsReported) {
  nn::Bundle b = nn::read_bundle(testing::kTinyBundle);
  for (nn::AgentModel& a : b.agents)
    for (Eigen::Index i = 0; i < a.background.features.size(); ++i)
      a.background.features.data()[i] += std::ldexp(0.3, -nn::kBackgroundGridBits);
  const Calibration cal = synthetic_calibration(24, 8, 1000);
  const Generated g = generate(b, cal.frames, cal.note);
  for (const QAgent& a : g.quantised.q.agents) {
    EXPECT_GT(a.bg_rounding_max, 0.0) << "agent " << a.index;
    EXPECT_LE(a.bg_rounding_max, std::ldexp(0.5, -a.extractor.back().out_frac))
        << "agent " << a.index;
  }
  EXPECT_NE(g.emitted.files.at("report.md").find("agent 1 rounded to Q"), std::string::npos);
}

TEST(Errors, AccumulatorsProved) {
  const QFlight& q = testing::tiny().quantised.q;
  for (const QAgent& a : q.agents)
    for (const auto* ls : {&a.conv, &a.extractor, &a.head})
      for (const QLayer& l : *ls) {
        EXPECT_LT(l.acc_bound, 4.6e18) << l.name;
        EXPECT_GE(l.shift(), 0) << l.name;
        // int32 only where the exact sign-aware range fits.
        EXPECT_LE(l.acc_lo, 0) << l.name;
        EXPECT_GE(l.acc_hi, 0) << l.name;
        if (!l.acc64) {
          EXPECT_GE(l.acc_lo, -2147483648LL) << l.name;
          EXPECT_LE(l.acc_hi, 2147483647LL) << l.name;
          EXPECT_EQ(l.block, 0) << l.name;
        }
      }
}

// The first extractor layer's output is the one wide tensor: 8 more
// fraction bits than its int16 format over the same real range; the
// features (the API, DeepSHAP's input) stay int16. Its consumer's int32 x
// int16 products are proved like any other, and the wide values on the
// calibration frames do not saturate.
TEST(Errors, FirstExtractorOutputIsWide) {
  const QFlight& q = testing::tiny().quantised.q;
  for (const QAgent& a : q.agents) {
    const QLayer& e0 = a.extractor.front();
    EXPECT_EQ(e0.out_bits, target::kWideBits) << "agent " << a.index;
    for (std::size_t l = 1; l < a.extractor.size(); ++l)
      EXPECT_EQ(a.extractor[l].out_bits, 16) << a.extractor[l].name;
    for (const QLayer& l : a.head) EXPECT_EQ(l.out_bits, 16) << l.name;
    EXPECT_EQ(a.extractor[1].in_frac, e0.out_frac);
    const auto t = std::find_if(a.tensors.begin(), a.tensors.end(),
                                [&](const TensorInfo& i) { return i.name == e0.name; });
    ASSERT_NE(t, a.tensors.end());
    EXPECT_EQ(t->word_bits, 24);
    EXPECT_EQ(t->saturated, 0) << "agent " << a.index;
    EXPECT_GT(t->samples, 0);
    // The same real range as an int16 format 8 bits coarser would have.
    EXPECT_NEAR(t->format_max(), std::ldexp(32767.0, -(e0.out_frac - 8)), 1e-3 * t->format_max());
  }
  EXPECT_NE(testing::tiny().emitted.files.at("jezero_agent1.cpp").find("target::dense_wide<"),
            std::string::npos);
}

// The change a change-reading detector reads has its own row: counted by the
// reference on the calibration matrices, in the SHAP format, and printed.
TEST(Errors, DetectorChangeHasItsOwnSaturationRow) {
  const QFlight& q = testing::tiny().quantised.q;
  ASSERT_TRUE(q.detector_reads_change);
  EXPECT_EQ(q.shap_change_info.name, "shap.change");
  EXPECT_EQ(q.shap_change_info.frac, q.shap_frac);
  EXPECT_EQ(q.shap_change_info.size, q.actions * q.features);
  // Every calibration matrix after an agent's first is read with its change.
  EXPECT_GT(q.shap_change_info.samples, 0);
  EXPECT_LT(q.shap_change_info.samples, q.shap_info.samples);
  EXPECT_GT(q.shap_change_info.calib_max, 0.0);
  EXPECT_NE(testing::tiny().emitted.files.at("report.md").find("| shap.change | "),
            std::string::npos);
}

// Every int32 block the generator chose holds its partial sums: recomputed
// here from the weights and the input range the layer sees (conv0: bytes;
// the others: the previous layer's output range, its accumulator range
// through the activation).
TEST(Errors, Int32BlocksProved) {
  const QFlight& q = testing::tiny().quantised.q;
  int blocked = 0;
  for (const QAgent& a : q.agents) {
    std::int64_t lo = 0, hi = 255;
    std::vector<const QLayer*> chain;
    for (const auto* ls : {&a.conv, &a.extractor, &a.head})
      for (const QLayer& l : *ls) chain.push_back(&l);
    for (const QLayer* l : chain) {
      const int per_out = static_cast<int>(l->w.size()) / l->out;
      const int unit = l->kind == QLayer::Kind::Conv ? 9 : 1;
      for (int o = 0; o < l->out; ++o) {  // the accumulator range itself
        std::int64_t rl = l->b[static_cast<std::size_t>(o)], rh = rl;
        for (int i = 0; i < per_out; ++i) {
          const std::int64_t w = l->w[static_cast<std::size_t>(o * per_out + i)];
          rl += std::min(w * lo, w * hi);
          rh += std::max(w * lo, w * hi);
        }
        ASSERT_GE(rl, l->acc_lo) << l->name << " row " << o;
        ASSERT_LE(rh, l->acc_hi) << l->name << " row " << o;
      }
      if (l->acc64 && l->block > 0) {
        ++blocked;
        for (int o = 0; o < l->out; ++o)
          for (int u0 = 0; u0 < per_out; u0 += l->block * unit) {
            // Plain: one sum of x w; split: x (w >> 8) and x (w & 255).
            std::int64_t bl[2] = {0, 0}, bh[2] = {0, 0};
            for (int i = u0; i < std::min(per_out, u0 + l->block * unit); ++i) {
              const std::int64_t w = l->w[static_cast<std::size_t>(o * per_out + i)];
              const std::int64_t part[2] = {l->split ? w >> 8 : w, l->split ? w & 255 : 0};
              for (int k = 0; k < 2; ++k) {
                bl[k] += std::min(part[k] * lo, part[k] * hi);
                bh[k] += std::max(part[k] * lo, part[k] * hi);
              }
            }
            for (int k = 0; k < 2; ++k) {
              ASSERT_GE(bl[k], -2147483648LL) << l->name << " row " << o << " block at " << u0;
              ASSERT_LE(bh[k], 2147483647LL) << l->name << " row " << o << " block at " << u0;
            }
          }
      }
      const auto act = l->act == QAct::LeakyRelu ? target::Act::LeakyRelu
                       : l->act == QAct::Relu    ? target::Act::Relu
                                                 : target::Act::None;
      const auto out = [&](std::int64_t acc) -> std::int64_t {
        return l->out_bits == target::kWideBits ? target::requant_act24(act, acc, l->shift())
                                                : target::requant_act(act, acc, l->shift());
      };
      lo = std::min<std::int64_t>(0, out(l->acc_lo));
      hi = std::max<std::int64_t>(0, out(l->acc_hi));
    }
  }
  EXPECT_GT(blocked, 0);  // the fixture has layers that need int64 with int32 blocks
}

}  // namespace
}  // namespace jezero::codegen
