#include "common/stats.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>

namespace jezero {

namespace {

// Nearest rank of quantile q in a sorted, non-empty sample.
double nearest_rank(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return nearest_rank(v, q);
}

Summary summarize(std::vector<double> v) {
  Summary s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p95 = nearest_rank(v, 0.95);
  s.min = v.front();
  s.max = v.back();
  return s;
}

nlohmann::json to_json(const Summary& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"p95", s.p95}, {"max", s.max}, {"min", s.min}};
}

double sign_test_p(int first_only, int second_only) {
  const int n = first_only + second_only;
  // Sum of C(n, k) / 2^n for k >= first_only, in logs so large n stays finite.
  const double log_total = std::lgamma(n + 1.0) - n * std::log(2.0);
  double p = 0.0;
  for (int k = std::max(0, first_only); k <= n; ++k)
    p += std::exp(log_total - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0));
  return std::min(1.0, p);
}

}  // namespace jezero
