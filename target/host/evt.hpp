#pragma once
// Extreme-value fits for measurement-based probabilistic WCET (host side):
// block maxima of the execution times, Gumbel and GEV by maximum likelihood
// (NLopt), and the time exceeded with a given probability per activation.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace jezero::wcet {

// Maxima of consecutive blocks of `block` samples (a last partial block is
// dropped). Throws std::invalid_argument when block < 1.
std::vector<double> block_maxima(const std::vector<double>& x, int block);

struct EvFit {
  std::string family;  // "gumbel" or "gev"
  double mu = 0;       // location
  double sigma = 0;    // scale (> 0)
  double xi = 0;       // shape (0 for Gumbel; > 0 heavy tail, < 0 bounded)
  double log_likelihood = 0;
  double ks_distance = 0;  // sup |F_emp - F_fit| on the fitted maxima
  int n = 0;               // maxima fitted
  bool converged = false;
  double cdf(double x) const;
  // x with cdf(x) = 1 - p (the block maximum exceeded with probability p).
  double quantile_exceedance(double p) const;
};

// Maximum likelihood fits; the data are the block maxima (at least 10).
EvFit fit_gumbel(const std::vector<double>& maxima);
EvFit fit_gev(const std::vector<double>& maxima);

// The execution time exceeded with probability p per activation, from a fit
// of maxima of blocks of `block` activations: P(block max > x) = 1 - (1 - p)^block.
double pwcet(const EvFit& fit, int block, double p_per_activation);
// P(one activation > x) implied by the fit: 1 - cdf(x)^(1/block).
double exceedance_per_activation(const EvFit& fit, int block, double x);

nlohmann::json to_json(const EvFit& f);

}  // namespace jezero::wcet
