// Independence tests on sequences whose answer is known.
#include <gtest/gtest.h>

#include <cmath>

#include "common/rng.hpp"
#include "target/host/iid.hpp"

namespace jezero::wcet {
namespace {

std::vector<double> iid_normal(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(rng.normal());
  return x;
}

TEST(Iid, ChiSquareTailAgreesWithKnownValues) {
  // chi2 upper 5 % points: 18.307 (10 dof), 31.410 (20 dof).
  EXPECT_NEAR(chi_square_sf(18.307, 10), 0.05, 0.002);
  EXPECT_NEAR(chi_square_sf(31.410, 20), 0.05, 0.002);
  EXPECT_DOUBLE_EQ(chi_square_sf(0, 5), 1.0);
}

TEST(Iid, RunsTestByHand) {
  // Median of 1..8 (nearest upper) is 5: signs of 1 2 3 4 6 7 8 (5 dropped)
  // in this order 1 6 2 7 3 8 4: 0 1 0 1 0 1 0 -> 7 runs, n1 = 3, n2 = 4:
  // mu = 2*3*4/7 + 1 = 4.4286, var = 24 (24 - 7) / (49 * 6) = 1.3878.
  const TestResult t = runs_test({1, 6, 2, 7, 3, 8, 4, 5});
  EXPECT_NEAR(t.statistic, (7 - (24.0 / 7 + 1)) / std::sqrt(24.0 * 17 / 294), 1e-12);
  EXPECT_NEAR(t.p_value, std::erfc(std::abs(t.statistic) / std::sqrt(2.0)), 1e-15);
}

TEST(Iid, IndependentSamplesPass) {
  const IidVerdict v = iid_tests(iid_normal(2000, 5));
  EXPECT_GT(v.ljung_box.p_value, 0.05);
  EXPECT_GT(v.runs.p_value, 0.05);
  EXPECT_GT(v.ks_halves.p_value, 0.05);
  EXPECT_TRUE(v.independent);
  EXPECT_TRUE(v.identically_distributed);
}

TEST(Iid, CorrelatedAlternatingAndDriftingSamplesFail) {
  Rng rng(6);
  std::vector<double> ar(2000), alt(2000), drift(2000);
  double a = 0;
  for (int i = 0; i < 2000; ++i) {
    a = 0.8 * a + rng.normal();  // AR(1)
    ar[static_cast<std::size_t>(i)] = a;
    alt[static_cast<std::size_t>(i)] = (i % 2 ? 1.0 : -1.0) + 0.1 * rng.normal();
    drift[static_cast<std::size_t>(i)] = i / 1000.0 + 0.1 * rng.normal();
  }
  EXPECT_LT(ljung_box(ar, 20).p_value, 1e-6);
  EXPECT_LT(runs_test(alt).p_value, 1e-6);
  EXPECT_FALSE(iid_tests(ar).independent);
  EXPECT_LT(iid_tests(drift).ks_halves.p_value, 1e-6);
}

TEST(Iid, KsOfIdenticalSamplesIsZero) {
  const auto x = iid_normal(100, 7);
  const TestResult t = ks_two_sample(x, x);
  EXPECT_DOUBLE_EQ(t.statistic, 0.0);
  EXPECT_DOUBLE_EQ(t.p_value, 1.0);
  // Disjoint samples: D = 1.
  EXPECT_DOUBLE_EQ(ks_two_sample({1, 2, 3}, {4, 5, 6}).statistic, 1.0);
}

}  // namespace
}  // namespace jezero::wcet
