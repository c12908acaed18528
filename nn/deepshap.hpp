#pragma once
// DeepSHAP reference (Lundberg & Lee 2017; paper Sec. 3.4.1, 4.2): SHAP values
// of the F features for each of the A actions of the actor head, with the
// DeepLIFT rescale rule at every nonlinearity, averaged over a background
// (the paper's 1000 samples, or a weighted summary such as k-means centres).
// In double: the values of one action sum to f(x) - E_b[f(b)] to rounding.
#include <vector>

#include "nn/networks.hpp"

namespace jezero::nn {

struct Background {
  Mat<double> features;         // F x N
  std::vector<double> weights;  // N, non-negative, summing to 1
  bool summary = false;         // true when weights come from a summary (k-means)
  int size() const { return static_cast<int>(features.cols()); }
};

// Equal weights over samples (the paper's form), the samples on the grid
// below (on_background_grid): every background the project builds from
// flown or random features is one the flight code holds exactly.
Background uniform_background(const Mat<double>& samples);

// The grid a bundle's background features are stored on: multiples of
// 2^-kBackgroundGridBits, so the flight code's int16 features (Q12, or finer
// when they are smaller) hold them exactly and float and fixed-point DeepSHAP
// explain against the same background. DeepLIFT's rescale multiplier
// (L(z) - L(z0)) / (z - z0) is as steep as 1 / |z - z0| where z and z0
// straddle a kink: rounding run v8's backgrounds to Q12 (at most 1.2e-4 per
// feature) moved its float SHAP values by up to 1.3e-4 (docs/codegen.md,
// "The background weights, and the background on the grid").
inline constexpr int kBackgroundGridBits = 12;
// `samples` rounded half up to that grid.
Mat<double> on_background_grid(const Mat<double>& samples);
// Throws std::invalid_argument when weights are negative, do not sum to 1 or
// do not match the samples.
void validate(const Background& bg, int features);

// Below this |x - x0| the rescale multiplier is the derivative at the midpoint.
inline constexpr double kRescaleTiny = 1e-9;

// A x F matrix: row a holds the SHAP values of the F features for action a.
Mat<double> deep_shap(const Mlp<double>& head, const Vec<double>& x, const Background& bg);
// E_b[f(b)] (A).
Vec<double> expected_output(const Mlp<double>& head, const Background& bg);
Vec<double> head_output(const Mlp<double>& head, const Vec<double>& x);

}  // namespace jezero::nn
