// DeepSHAP: summation to delta, and exact Shapley values on a linear model
// (computed here by enumerating every coalition).
#include <gtest/gtest.h>

#include <cmath>

#include "nn/bundle.hpp"
#include "nn/deepshap.hpp"
#include "nn/export.hpp"
#include "tests/nn/nn_fixtures.hpp"

namespace jezero::nn {
namespace {

using test::random_mat;

Mlp<double> random_head(Rng& rng) {
  Mlp<double> m({16, 64, 64, 64, 3}, {Act::LeakyRelu, Act::LeakyRelu, Act::LeakyRelu, Act::Tanh});
  m.init(rng);
  return m;
}

TEST(DeepShap, SumsToDeltaOverAThousandSamples) {
  Rng rng(41);
  const Mlp<double> head = random_head(rng);
  const Background bg = uniform_background(random_mat(rng, 16, 1000, -2, 2));
  const Vec<double> x = random_mat(rng, 16, 1, -2, 2);
  const Mat<double> phi = deep_shap(head, x, bg);
  ASSERT_EQ(phi.rows(), 3);
  ASSERT_EQ(phi.cols(), 16);
  const Vec<double> delta = head_output(head, x) - expected_output(head, bg);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(phi.row(a).sum(), delta(a), 1e-9) << "action " << a;
}

TEST(DeepShap, SumsToDeltaWithWeightedSummary) {
  Rng rng(42);
  const Mlp<double> head = random_head(rng);
  Background bg;
  bg.features = random_mat(rng, 16, 10, -1, 1);
  bg.summary = true;
  bg.weights = {0.3, 0.2, 0.1, 0.1, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05};
  // including a background sample equal to x in some features (the tiny rule)
  Vec<double> x = random_mat(rng, 16, 1, -1, 1);
  x.head(4) = bg.features.col(0).head(4);
  const Mat<double> phi = deep_shap(head, x, bg);
  const Vec<double> delta = head_output(head, x) - expected_output(head, bg);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(phi.row(a).sum(), delta(a), 1e-9);
}

TEST(DeepShap, EqualsExactShapleyOnALinearModel) {
  Rng rng(43);
  const int F = 8;
  Mlp<double> lin({F, 2}, {Act::None});
  lin.init(rng);
  Background bg;
  bg.features = random_mat(rng, F, 3);
  bg.weights = {0.5, 0.3, 0.2};
  const Vec<double> x = random_mat(rng, F, 1);
  const Mat<double> phi = deep_shap(lin, x, bg);
  // Interventional value v(S) = E_b f(x_S, b_rest); Shapley by enumeration.
  auto value = [&](unsigned mask, int out) {
    double v = 0;
    for (int j = 0; j < 3; ++j) {
      Vec<double> z = bg.features.col(j);
      for (int i = 0; i < F; ++i)
        if (mask & (1u << i)) z(i) = x(i);
      v += bg.weights[static_cast<std::size_t>(j)] * head_output(lin, z)(out);
    }
    return v;
  };
  std::vector<double> fact(F + 1, 1.0);
  for (int i = 1; i <= F; ++i)
    fact[static_cast<std::size_t>(i)] = fact[static_cast<std::size_t>(i - 1)] * i;
  for (int out = 0; out < 2; ++out)
    for (int i = 0; i < F; ++i) {
      double s = 0;
      for (unsigned mask = 0; mask < (1u << F); ++mask) {
        if (mask & (1u << i)) continue;
        const int k = __builtin_popcount(mask);
        const double w =
            fact[static_cast<std::size_t>(k)] * fact[static_cast<std::size_t>(F - k - 1)] / fact[F];
        s += w * (value(mask | (1u << i), out) - value(mask, out));
      }
      EXPECT_NEAR(phi(out, i), s, 1e-12) << "output " << out << " feature " << i;
    }
}

TEST(DeepShap, HeadFromAgentGraphMatchesActor) {
  const Bundle b = make_random_bundle(test::tiny_arch(), 9, 1, 16);
  const Mlp<double> head = actor_head_from_graph(b.agents[0].graph, "mem");
  Actor<float> actor = actor_from_graph(b.agents[0].graph, b.arch, "mem");
  Rng rng(44);
  Mat<float> ft = random_mat(rng, b.arch.frame_size(), 1, 0, 1).cast<float>();
  Mat<float> fp = random_mat(rng, b.arch.frame_size(), 1, 0, 1).cast<float>();
  typename Actor<float>::Pass p;
  actor.forward(ft, fp, p);
  const Vec<double> out = head_output(head, p.features.col(0).cast<double>());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(out(k), p.action(k, 0), 1e-6);
  const Mat<double> phi = deep_shap(head, p.features.col(0).cast<double>(), b.agents[0].background);
  const Vec<double> delta = out - expected_output(head, b.agents[0].background);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(phi.row(k).sum(), delta(k), 1e-9);
}

// On the grid: every value a multiple of 2^-12 (so int16 at Q12 or finer
// holds it), within half a step of the sample, and rounding again is exact.
TEST(DeepShap, BackgroundGridHoldsInQ12) {
  Rng rng(46);
  const Mat<double> x = random_mat(rng, 16, 200, -7, 7);
  const Mat<double> g = on_background_grid(x);
  const double step = std::ldexp(1.0, -kBackgroundGridBits);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double q = g.data()[i] / step;
    EXPECT_EQ(q, std::round(q)) << i;
    EXPECT_LE(std::abs(g.data()[i] - x.data()[i]), step / 2) << i;
  }
  EXPECT_EQ(on_background_grid(g), g);
  // Ties round up, as the integer spec rounds.
  Mat<double> tie(1, 2);
  tie << 0.5 * step, -0.5 * step;
  EXPECT_EQ(on_background_grid(tie)(0, 0), step);
  EXPECT_EQ(on_background_grid(tie)(0, 1), 0.0);
}

TEST(DeepShap, RejectsBadBackground) {
  Rng rng(45);
  const Mlp<double> head = random_head(rng);
  Background bg = uniform_background(random_mat(rng, 16, 4));
  bg.weights[0] = 0.9;
  EXPECT_THROW(deep_shap(head, Vec<double>::Zero(16), bg), std::invalid_argument);
  EXPECT_THROW(deep_shap(head, Vec<double>::Zero(16), uniform_background(random_mat(rng, 15, 4))),
               std::invalid_argument);
}

}  // namespace
}  // namespace jezero::nn
