#include "nn/deepshap.hpp"

#include <cmath>
#include <stdexcept>

namespace jezero::nn {

Background uniform_background(const Mat<double>& samples) {
  Background bg;
  bg.features = on_background_grid(samples);
  bg.weights.assign(static_cast<std::size_t>(samples.cols()),
                    1.0 / static_cast<double>(samples.cols()));
  return bg;
}

Mat<double> on_background_grid(const Mat<double>& samples) {
  const double scale = std::ldexp(1.0, kBackgroundGridBits);
  return samples.unaryExpr([scale](double v) { return std::floor(v * scale + 0.5) / scale; });
}

void validate(const Background& bg, int features) {
  if (bg.features.rows() != features)
    throw std::invalid_argument("background has " + std::to_string(bg.features.rows()) +
                                " features, the head needs " + std::to_string(features));
  if (bg.features.cols() == 0) throw std::invalid_argument("background is empty");
  if (static_cast<Eigen::Index>(bg.weights.size()) != bg.features.cols())
    throw std::invalid_argument("background has " + std::to_string(bg.features.cols()) +
                                " samples but " + std::to_string(bg.weights.size()) + " weights");
  double sum = 0.0;
  for (double w : bg.weights) {
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("background weight is negative or not finite");
    sum += w;
  }
  if (std::abs(sum - 1.0) > 1e-9)
    throw std::invalid_argument("background weights sum to " + std::to_string(sum) + ", not 1");
  if (!bg.features.allFinite()) throw std::invalid_argument("background features are not finite");
}

namespace {

void forward_pre(const Mlp<double>& head, const Vec<double>& x, std::vector<Vec<double>>& pre,
                 std::vector<Vec<double>>& post) {
  const std::size_t L = head.layers.size();
  pre.resize(L);
  post.resize(L);
  for (std::size_t l = 0; l < L; ++l) {
    const Vec<double>& in = l == 0 ? x : post[l - 1];
    pre[l] = head.layers[l].W * in + head.layers[l].b.col(0);
    post[l] = pre[l].unaryExpr([&](double v) { return act_scalar(head.acts[l], v); });
  }
}

}  // namespace

Vec<double> head_output(const Mlp<double>& head, const Vec<double>& x) {
  std::vector<Vec<double>> pre, post;
  forward_pre(head, x, pre, post);
  return post.back();
}

Vec<double> expected_output(const Mlp<double>& head, const Background& bg) {
  Vec<double> e = Vec<double>::Zero(head.out());
  for (int j = 0; j < bg.size(); ++j)
    e += bg.weights[static_cast<std::size_t>(j)] * head_output(head, bg.features.col(j));
  return e;
}

Mat<double> deep_shap(const Mlp<double>& head, const Vec<double>& x, const Background& bg) {
  validate(bg, head.in());
  if (x.size() != head.in()) throw std::invalid_argument("deep_shap: input has the wrong size");
  const std::size_t L = head.layers.size();
  std::vector<Vec<double>> px, pxo, pb, pbo;
  forward_pre(head, x, px, pxo);
  Mat<double> phi = Mat<double>::Zero(head.out(), head.in());
  Mat<double> M;
  for (int j = 0; j < bg.size(); ++j) {
    const Vec<double> b = bg.features.col(j);
    forward_pre(head, b, pb, pbo);
    // M (A x n_l): multipliers of the A outputs with respect to layer l's output.
    M = Mat<double>::Identity(head.out(), head.out());
    for (std::size_t l = L; l-- > 0;) {
      for (Eigen::Index k = 0; k < px[l].size(); ++k) {
        const double d = px[l](k) - pb[l](k);
        const double r = std::abs(d) < kRescaleTiny
                             ? act_derivative(head.acts[l], 0.5 * (px[l](k) + pb[l](k)))
                             : (pxo[l](k) - pbo[l](k)) / d;
        M.col(k) *= r;
      }
      M = (M * head.layers[l].W).eval();
    }
    phi += bg.weights[static_cast<std::size_t>(j)] *
           (M.array().rowwise() * (x - b).transpose().array()).matrix();
  }
  return phi;
}

}  // namespace jezero::nn
