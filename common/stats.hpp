#pragma once
// Distribution summaries that reports print beside each other.
#include <nlohmann/json_fwd.hpp>
#include <vector>

namespace jezero {

struct Summary {
  int n = 0;
  double mean = 0, p95 = 0, max = 0, min = 0;
};

// p95 is the nearest-rank 95th percentile; an empty sample gives n = 0 and zeros.
Summary summarize(std::vector<double> values);
nlohmann::json to_json(const Summary& s);

// Nearest-rank quantile q in [0, 1] (q = 0.95: Summary's p95); 0 when empty.
double quantile(std::vector<double> values, double q);

// One-sided exact sign test (McNemar's, exact) for paired successes: of the
// pairs where exactly one side succeeded, `first_only` went to the first
// side and `second_only` to the second. The chance of at least `first_only`
// of those when both sides succeed equally often: P(X >= first_only),
// X ~ Binomial(first_only + second_only, 1/2). 1 when there are none.
double sign_test_p(int first_only, int second_only);

}  // namespace jezero
