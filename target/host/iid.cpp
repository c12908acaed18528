// Independence and identical-distribution tests on timing samples.
#include "target/host/iid.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace jezero::wcet {

double chi_square_sf(double q, int dof) {
  if (dof < 1) throw std::invalid_argument("chi-square needs dof >= 1");
  if (q <= 0) return 1.0;
  const double k = dof;
  const double z = (std::cbrt(q / k) - (1.0 - 2.0 / (9.0 * k))) / std::sqrt(2.0 / (9.0 * k));
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

TestResult ljung_box(const std::vector<double>& x, int lags) {
  const int n = static_cast<int>(x.size());
  if (lags < 1 || n <= lags + 1) throw std::invalid_argument("ljung_box: need n > lags + 1");
  double mean = 0;
  for (double v : x) mean += v;
  mean /= n;
  double c0 = 0;
  for (double v : x) c0 += (v - mean) * (v - mean);
  TestResult t;
  if (!(c0 > 0)) return t;  // constant: no correlation to speak of
  double q = 0;
  for (int k = 1; k <= lags; ++k) {
    double ck = 0;
    for (int i = k; i < n; ++i)
      ck += (x[static_cast<std::size_t>(i)] - mean) * (x[static_cast<std::size_t>(i - k)] - mean);
    const double r = ck / c0;
    q += r * r / (n - k);
  }
  t.statistic = static_cast<double>(n) * (n + 2) * q;
  t.p_value = chi_square_sf(t.statistic, lags);
  return t;
}

TestResult runs_test(const std::vector<double>& x) {
  std::vector<double> s = x;
  if (s.empty()) throw std::invalid_argument("runs_test: no samples");
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
  const double median = s[s.size() / 2];
  std::vector<int> sign;
  for (double v : x)
    if (v != median) sign.push_back(v > median ? 1 : 0);
  TestResult t;
  double n1 = 0, n2 = 0, runs = 0;
  for (std::size_t i = 0; i < sign.size(); ++i) {
    (sign[i] ? n1 : n2) += 1;
    if (i == 0 || sign[i] != sign[i - 1]) runs += 1;
  }
  const double n = n1 + n2;
  if (n1 < 1 || n2 < 1) return t;  // all on one side: nothing to test
  const double mu = 2 * n1 * n2 / n + 1;
  const double var = 2 * n1 * n2 * (2 * n1 * n2 - n) / (n * n * (n - 1));
  t.statistic = (runs - mu) / std::sqrt(var);
  t.p_value = std::erfc(std::abs(t.statistic) / std::sqrt(2.0));
  return t;
}

TestResult ks_two_sample(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("ks_two_sample: empty sample");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double d = 0;
  while (i < a.size() && j < b.size()) {
    const double v = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == v) ++i;
    while (j < b.size() && b[j] == v) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  const double ne = std::sqrt(na * nb / (na + nb));
  const double lambda = (ne + 0.12 + 0.11 / ne) * d;
  double p = 0;
  for (int k = 1; k <= 100; ++k)
    p += 2.0 * ((k % 2) ? 1.0 : -1.0) * std::exp(-2.0 * k * k * lambda * lambda);
  TestResult t;
  t.statistic = d;
  t.p_value = lambda < 1e-3 ? 1.0 : std::clamp(p, 0.0, 1.0);
  return t;
}

IidVerdict iid_tests(const std::vector<double>& x, double alpha) {
  IidVerdict v;
  v.alpha = alpha;
  v.lags = std::max(1, std::min(20, static_cast<int>(x.size()) / 5));
  v.ljung_box = ljung_box(x, v.lags);
  v.runs = runs_test(x);
  const auto half = static_cast<std::ptrdiff_t>(x.size() / 2);
  v.ks_halves = ks_two_sample({x.begin(), x.begin() + half}, {x.begin() + half, x.end()});
  v.independent = v.ljung_box.p_value >= alpha && v.runs.p_value >= alpha;
  v.identically_distributed = v.ks_halves.p_value >= alpha;
  return v;
}

nlohmann::json to_json(const IidVerdict& v) {
  auto t = [](const TestResult& r) {
    return nlohmann::json{{"statistic", r.statistic}, {"p_value", r.p_value}};
  };
  return {{"ljung_box", t(v.ljung_box)},
          {"lags", v.lags},
          {"runs", t(v.runs)},
          {"ks_halves", t(v.ks_halves)},
          {"alpha", v.alpha},
          {"independent", v.independent},
          {"identically_distributed", v.identically_distributed}};
}

}  // namespace jezero::wcet
