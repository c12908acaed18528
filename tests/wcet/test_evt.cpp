// Extreme-value fits against samples drawn from known distributions by
// their inverse CDF, and the closed-form quantiles.
#include <gtest/gtest.h>

#include <cmath>

#include "common/rng.hpp"
#include "target/host/evt.hpp"

namespace jezero::wcet {
namespace {

std::vector<double> gev_sample(double mu, double sigma, double xi, int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x;
  for (int i = 0; i < n; ++i) {
    const double u = 1.0 - rng.uniform();  // (0, 1]
    const double y = -std::log(u);
    x.push_back(xi == 0 ? mu - sigma * std::log(y) : mu + sigma / xi * (std::pow(y, -xi) - 1.0));
  }
  return x;
}

TEST(Evt, BlockMaximaByHand) {
  EXPECT_EQ(block_maxima({1, 5, 2, 7, 3, 0, 9}, 2), (std::vector<double>{5, 7, 3}));
  EXPECT_EQ(block_maxima({4, 1}, 1), (std::vector<double>{4, 1}));
  EXPECT_THROW(block_maxima({1}, 0), std::invalid_argument);
}

TEST(Evt, GumbelQuantileIsTheClosedForm) {
  EvFit f;
  f.mu = 100;
  f.sigma = 5;
  // x = mu - sigma ln(-ln(1 - p)); p = 1 - e^-1 gives x = mu.
  EXPECT_NEAR(f.quantile_exceedance(1.0 - std::exp(-1.0)), 100.0, 1e-9);
  EXPECT_NEAR(f.quantile_exceedance(1e-9), 100.0 - 5.0 * std::log(-std::log1p(-1e-9)), 1e-9);
  EXPECT_NEAR(1.0 - f.cdf(f.quantile_exceedance(1e-3)), 1e-3, 1e-12);
}

TEST(Evt, GumbelFitRecoversItsParameters) {
  const auto x = gev_sample(100, 5, 0, 4000, 11);
  const EvFit f = fit_gumbel(x);
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.mu, 100, 0.5);   // standard error ~ 1.05 sigma / sqrt(n) = 0.08
  EXPECT_NEAR(f.sigma, 5, 0.3);  // ~ 0.78 sigma / sqrt(n) = 0.06
  EXPECT_LT(f.ks_distance, 0.03);
}

TEST(Evt, GevFitRecoversAHeavyTail) {
  const auto x = gev_sample(50, 2, 0.2, 4000, 12);
  const EvFit f = fit_gev(x);
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.mu, 50, 0.3);
  EXPECT_NEAR(f.sigma, 2, 0.15);
  EXPECT_NEAR(f.xi, 0.2, 0.05);
  // On Gumbel data the shape comes out near 0.
  EXPECT_NEAR(fit_gev(gev_sample(0, 1, 0, 4000, 13)).xi, 0.0, 0.05);
}

TEST(Evt, PwcetIsExceededWithTheAskedProbabilityPerActivation) {
  EvFit f;
  f.mu = 1000;
  f.sigma = 20;
  const int block = 50;
  const double x = pwcet(f, block, 1e-9);
  // P(block max > x) = 1 - (1 - 1e-9)^50 (1 - cdf near 1 keeps ~8 digits).
  EXPECT_NEAR(1.0 - f.cdf(x), -std::expm1(50 * std::log1p(-1e-9)), 1e-13);
  EXPECT_NEAR(exceedance_per_activation(f, block, x), 1e-9, 1e-15);
  EXPECT_GT(x, f.quantile_exceedance(1e-6));
}

TEST(Evt, TooFewMaximaAreRefused) { EXPECT_THROW(fit_gumbel({1, 2, 3}), std::invalid_argument); }

}  // namespace
}  // namespace jezero::wcet
