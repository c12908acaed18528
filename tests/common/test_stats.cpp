// Nearest-rank quantiles: what the recovery's alarm threshold and the
// reports' p95 rest on.
#include <gtest/gtest.h>

#include <vector>

#include "common/stats.hpp"

namespace jezero {
namespace {

TEST(Stats, QuantileIsTheNearestRank) {
  const std::vector<double> v = {5, 1, 4, 2, 3, 10, 9, 8, 7, 6};  // 1..10, unsorted
  EXPECT_EQ(quantile(v, 0.0), 1.0);
  EXPECT_EQ(quantile(v, 0.1), 1.0);
  EXPECT_EQ(quantile(v, 0.11), 2.0);
  EXPECT_EQ(quantile(v, 0.5), 5.0);
  EXPECT_EQ(quantile(v, 0.99), 10.0);
  EXPECT_EQ(quantile(v, 1.0), 10.0);
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  // A threshold at the 0.9 quantile lets exactly one value in ten above it.
  const double t = quantile(v, 0.9);
  int above = 0;
  for (double x : v) above += x > t ? 1 : 0;
  EXPECT_EQ(above, 1);
}

TEST(Stats, SummaryP95MatchesTheQuantile) {
  std::vector<double> v;
  for (int i = 1; i <= 200; ++i) v.push_back(i * 0.5);
  EXPECT_EQ(summarize(v).p95, quantile(v, 0.95));
  EXPECT_EQ(summarize(v).p95, 95.0);
}

}  // namespace
}  // namespace jezero
