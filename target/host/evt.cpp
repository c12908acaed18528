// Gumbel and GEV maximum likelihood with NLopt (derivative-free subplex on
// standardised data, started from the method of moments).
#include "target/host/evt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <numbers>
#include <stdexcept>

namespace jezero::wcet {

namespace {

constexpr double kXiGumbel = 1e-9;  // |xi| below this: the Gumbel limit

double gev_cdf(double x, double mu, double sigma, double xi) {
  const double z = (x - mu) / sigma;
  if (std::abs(xi) < kXiGumbel) return std::exp(-std::exp(-z));
  const double t = 1.0 + xi * z;
  if (t <= 0) return xi > 0 ? 0.0 : 1.0;
  return std::exp(-std::pow(t, -1.0 / xi));
}

// Negative log-likelihood of standardised maxima y; params (mu, log sigma[, xi]).
double gev_nll(const std::vector<double>& y, double mu, double log_sigma, double xi) {
  const double sigma = std::exp(log_sigma);
  double nll = static_cast<double>(y.size()) * log_sigma;
  for (double v : y) {
    const double z = (v - mu) / sigma;
    if (std::abs(xi) < kXiGumbel) {
      nll += z + std::exp(-z);
    } else {
      const double t = 1.0 + xi * z;
      if (t <= 0) return std::numeric_limits<double>::max();
      const double lt = std::log(t);
      nll += (1.0 + 1.0 / xi) * lt + std::exp(-lt / xi);
    }
  }
  return std::isfinite(nll) ? nll : std::numeric_limits<double>::max();
}

struct Standardised {
  std::vector<double> y;
  double mean = 0, sd = 1;
};

Standardised standardise(const std::vector<double>& x) {
  if (x.size() < 10) throw std::invalid_argument("extreme-value fit needs at least 10 maxima");
  Standardised s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  if (!(s.sd > 0)) s.sd = std::max(1e-12, std::abs(s.mean) * 1e-12);  // constant data
  for (double v : x) s.y.push_back((v - s.mean) / s.sd);
  return s;
}

void finish(EvFit& f, const Standardised& s, const std::vector<double>& maxima) {
  // Back to the data's units.
  f.mu = s.mean + s.sd * f.mu;
  f.sigma *= s.sd;
  f.n = static_cast<int>(maxima.size());
  std::vector<double> sorted = maxima;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  double d = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double F = f.cdf(sorted[i]);
    d = std::max({d, std::abs(F - static_cast<double>(i) / n),
                  std::abs(F - static_cast<double>(i + 1) / n)});
  }
  f.ks_distance = d;
  f.log_likelihood -= n * std::log(s.sd);  // the density's Jacobian
}

EvFit fit(const std::vector<double>& maxima, bool gev) {
  const Standardised s = standardise(maxima);
  // Method of moments for the Gumbel: sd = sigma pi / sqrt 6, mean = mu + gamma sigma.
  const double sigma0 = std::sqrt(6.0) / std::numbers::pi;
  const double mu0 = -std::numbers::egamma * sigma0;
  std::vector<double> p = gev ? std::vector<double>{mu0, std::log(sigma0), 0.05}
                              : std::vector<double>{mu0, std::log(sigma0)};
  nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(p.size()));
  std::vector<double> lo = {-10, -10}, hi = {10, 5};
  if (gev) {
    lo.push_back(-1.0);
    hi.push_back(1.0);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_abs(1e-12);
  opt.set_maxeval(20000);
  auto objective = [&s, gev](const std::vector<double>& q) {
    return gev_nll(s.y, q[0], q[1], gev ? q[2] : 0.0);
  };
  using Obj = decltype(objective);
  opt.set_min_objective([](const std::vector<double>& q, std::vector<double>&,
                           void* data) { return (*static_cast<Obj*>(data))(q); },
                        &objective);
  EvFit f;
  f.family = gev ? "gev" : "gumbel";
  double best = 0;
  try {
    const nlopt::result r = opt.optimize(p, best);
    f.converged = r > 0;
  } catch (const std::exception&) {
    f.converged = false;
    best = objective(p);
  }
  f.mu = p[0];
  f.sigma = std::exp(p[1]);
  f.xi = gev ? p[2] : 0.0;
  f.log_likelihood = -best;
  finish(f, s, maxima);
  return f;
}

}  // namespace

std::vector<double> block_maxima(const std::vector<double>& x, int block) {
  if (block < 1) throw std::invalid_argument("block size must be at least 1");
  std::vector<double> out;
  const std::size_t b = static_cast<std::size_t>(block);
  for (std::size_t i = 0; i + b <= x.size(); i += b)
    out.push_back(*std::max_element(x.begin() + static_cast<std::ptrdiff_t>(i),
                                    x.begin() + static_cast<std::ptrdiff_t>(i + b)));
  return out;
}

EvFit fit_gumbel(const std::vector<double>& maxima) { return fit(maxima, false); }
EvFit fit_gev(const std::vector<double>& maxima) { return fit(maxima, true); }

double EvFit::cdf(double x) const { return gev_cdf(x, mu, sigma, xi); }

double EvFit::quantile_exceedance(double p) const {
  const double y = -std::log1p(-p);  // -log(1 - p), accurate for tiny p
  if (std::abs(xi) < kXiGumbel) return mu - sigma * std::log(y);
  return mu + sigma / xi * (std::pow(y, -xi) - 1.0);
}

double pwcet(const EvFit& fit, int block, double p_per_activation) {
  const double p_block = -std::expm1(static_cast<double>(block) * std::log1p(-p_per_activation));
  return fit.quantile_exceedance(p_block);
}

double exceedance_per_activation(const EvFit& fit, int block, double x) {
  const double F = fit.cdf(x);
  if (F <= 0) return 1.0;
  return -std::expm1(std::log(F) / static_cast<double>(block));
}

nlohmann::json to_json(const EvFit& f) {
  return {{"family", f.family},
          {"mu", f.mu},
          {"sigma", f.sigma},
          {"xi", f.xi},
          {"log_likelihood", f.log_likelihood},
          {"ks_distance", f.ks_distance},
          {"n", f.n},
          {"converged", f.converged}};
}

}  // namespace jezero::wcet
