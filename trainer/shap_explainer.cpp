#include "trainer/shap_explainer.hpp"

#include <cmath>

namespace jezero::trainer {

ShapExplainer::ShapExplainer(const nn::Mlp<double>& head, const nn::Background& background) {
  nn::validate(background, head.in());
  for (std::size_t l = 0; l < head.layers.size(); ++l) {
    W_.push_back(head.layers[l].W.cast<float>());
    b_.push_back(head.layers[l].b.col(0).cast<float>());
    acts_.push_back(head.acts[l]);
  }
  actions_ = head.out();
  bg_ = background.features.cast<float>();
  weights_.resize(bg_.cols(), 1);
  for (Eigen::Index j = 0; j < bg_.cols(); ++j)
    weights_(j) = static_cast<float>(background.weights[static_cast<std::size_t>(j)]);
  const std::size_t L = W_.size();
  pre_b_.resize(L);
  post_b_.resize(L);
  for (std::size_t l = 0; l < L; ++l) {
    const nn::Mat<float>& in = l == 0 ? bg_ : post_b_[l - 1];
    pre_b_[l] = (W_[l] * in).colwise() + b_[l].col(0);
    const nn::Act a = acts_[l];
    post_b_[l] = pre_b_[l].unaryExpr([a](float v) { return nn::act_scalar(a, v); });
  }
  pre_x_.resize(L);
  post_x_.resize(L);
  ratio_.resize(L);
}

const nn::Mat<float>& ShapExplainer::explain(const float* x_ptr) {
  const Eigen::Index F = bg_.rows(), N = bg_.cols();
  const Eigen::Map<const nn::Mat<float>> x(x_ptr, F, 1);
  const std::size_t L = W_.size();
  for (std::size_t l = 0; l < L; ++l) {
    const nn::Mat<float>& in = l == 0 ? nn::Mat<float>(x) : post_x_[l - 1];
    pre_x_[l] = W_[l] * in + b_[l];
    const nn::Act a = acts_[l];
    post_x_[l] = pre_x_[l].unaryExpr([a](float v) { return nn::act_scalar(a, v); });
    // Rescale multipliers of layer l's units, one column per background sample.
    ratio_[l].resize(pre_b_[l].rows(), N);
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index k = 0; k < pre_b_[l].rows(); ++k) {
        const double zx = pre_x_[l](k), zb = pre_b_[l](k, j);
        const double dz = zx - zb;
        ratio_[l](k, j) =
            std::abs(dz) < nn::kRescaleTiny
                ? static_cast<float>(nn::act_derivative(a, 0.5 * (zx + zb)))
                : static_cast<float>((static_cast<double>(post_x_[l](k)) - post_b_[l](k, j)) / dz);
      }
    }
  }
  phi_.resize(actions_, F);
  for (int a = 0; a < actions_; ++a) {
    // d_ (n_l x N): multipliers of output a with respect to layer l's input.
    d_ = ratio_[L - 1].row(a);
    d2_ = W_[L - 1].row(a).transpose() * d_;
    for (std::size_t l = L - 1; l-- > 0;) {
      d_ = d2_.cwiseProduct(ratio_[l]);
      d2_.noalias() = W_[l].transpose() * d_;
    }
    // phi[a, f] = sum_j w_j d(f, j) (x_f - b_fj)
    d_ = d2_.cwiseProduct((-bg_).colwise() + x.col(0));
    phi_.row(a) = (d_ * weights_).transpose();
  }
  return phi_;
}

}  // namespace jezero::trainer
