// Float against fixed point, on the calibration frames: action error in
// newtons and SHAP error within the bounds the report states, for the tiny
// fixture and (fewer frames) the default-size random bundle; and the range
// analysis holds (every accumulator proved, nothing saturated in the convs).
#include <gtest/gtest.h>

#include <cstdio>

#include "codegen/reference.hpp"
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
  }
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
}

TEST(Errors, AccumulatorsProved) {
  const QFlight& q = testing::tiny().quantised.q;
  for (const QAgent& a : q.agents)
    for (const auto* ls : {&a.conv, &a.extractor, &a.head})
      for (const QLayer& l : *ls) {
        EXPECT_LT(l.acc_bound, l.acc64 ? 4.6e18 : 2147483648.0) << l.name;
        EXPECT_GE(l.shift(), 0) << l.name;
      }
}

}  // namespace
}  // namespace jezero::codegen
