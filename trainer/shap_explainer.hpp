#pragma once
// DeepSHAP of an actor head against a fixed background, in float, with the
// background's forward pass computed once and the multipliers of all
// background samples chained through each dense layer as one matrix product.
// It computes what nn::deep_shap computes (the DeepLIFT rescale rule, the
// midpoint derivative below nn::kRescaleTiny), about 50 times faster, which
// the data set (60 000 matrices) and the in-loop detector need.
#include <vector>

#include "nn/deepshap.hpp"
#include "nn/networks.hpp"

namespace jezero::trainer {

class ShapExplainer {
 public:
  ShapExplainer(const nn::Mlp<double>& head, const nn::Background& background);
  // A x F SHAP matrix of the head at features x (F), row a = action a.
  const nn::Mat<float>& explain(const float* x);
  int features() const { return static_cast<int>(bg_.rows()); }
  int actions() const { return actions_; }

 private:
  std::vector<nn::Mat<float>> W_;  // per layer n_l x n_(l-1)
  std::vector<nn::Mat<float>> b_;  // per layer n_l x 1
  std::vector<nn::Act> acts_;
  nn::Mat<float> bg_;                           // F x N
  nn::Mat<float> weights_;                      // N x 1
  std::vector<nn::Mat<float>> pre_b_, post_b_;  // per layer n_l x N
  int actions_ = 0;
  // Scratch.
  std::vector<nn::Mat<float>> pre_x_, post_x_;
  std::vector<nn::Mat<float>> ratio_;
  nn::Mat<float> d_, d2_, phi_;
};

}  // namespace jezero::trainer
