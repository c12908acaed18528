#pragma once
// Tests that execution-time samples are independent and identically
// distributed, the precondition of an extreme-value fit (host side).
#include <nlohmann/json_fwd.hpp>
#include <vector>

namespace jezero::wcet {

struct TestResult {
  double statistic = 0;
  double p_value = 1;  // small: the hypothesis (independence / same distribution) is rejected
};

// Ljung-Box portmanteau test on the first `lags` autocorrelations:
// Q = n (n + 2) sum r_k^2 / (n - k), chi-square with `lags` degrees of
// freedom (p from the Wilson-Hilferty normal approximation).
TestResult ljung_box(const std::vector<double>& x, int lags);
// Wald-Wolfowitz runs test above / below the median (values equal to the
// median are dropped), normal approximation, two-sided.
TestResult runs_test(const std::vector<double>& x);
// Two-sample Kolmogorov-Smirnov test (asymptotic p), here first half
// against second half of the sequence.
TestResult ks_two_sample(std::vector<double> a, std::vector<double> b);

struct IidVerdict {
  TestResult ljung_box, runs, ks_halves;
  int lags = 0;
  double alpha = 0.05;
  bool independent = false;              // neither Ljung-Box nor runs rejects at alpha
  bool identically_distributed = false;  // KS on the halves does not reject at alpha
};
IidVerdict iid_tests(const std::vector<double>& x, double alpha = 0.05);
nlohmann::json to_json(const IidVerdict& v);

// Upper tail of the chi-square distribution (Wilson-Hilferty).
double chi_square_sf(double q, int dof);

}  // namespace jezero::wcet
