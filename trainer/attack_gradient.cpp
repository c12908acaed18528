#include "trainer/attack_gradient.hpp"

#include <algorithm>
#include <stdexcept>

namespace jezero::trainer {

AttackMethod attack_method_from_string(const std::string& s) {
  if (s == "fgsm") return AttackMethod::kFgsm;
  if (s == "pgd") return AttackMethod::kPgd;
  if (s == "random") return AttackMethod::kRandomSign;
  throw std::invalid_argument("attack method '" + s + "': expected fgsm, pgd or random");
}

std::string to_string(AttackMethod m) {
  switch (m) {
    case AttackMethod::kFgsm:
      return "fgsm";
    case AttackMethod::kPgd:
      return "pgd";
    case AttackMethod::kRandomSign:
      return "random";
  }
  return "?";
}

FrameAttack::FrameAttack(int px) : n_(3 * px * px) {}

void FrameAttack::band_forward(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws,
                               const nn::Mat<float>& t, const nn::Mat<float>& prev) {
  actor.forward(t, prev, pass_);
  action_ = pass_.action;
  if (draws.empty()) return;
  draw_pass_.resize(draws.size());
  for (std::size_t i = 0; i < draws.size(); ++i) {
    draws[i].forward(t, prev, draw_pass_[i]);
    action_ += draw_pass_[i].action;
  }
  action_ /= static_cast<float>(1 + draws.size());
}

double FrameAttack::loss_and_gradient(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws) {
  band_forward(actor, draws, t_, prev_);
  const nn::Mat<float> diff = action_ - clean_action_;
  // d|m - m0|^2 / dmu_i = 2 (m - m0) (1 - a_i^2) / n for m the mean of the
  // n networks' a_i: each network carries the band's error back, and the
  // frame gradients are averaged (the 1 / n after the sum).
  dmu_ = (2.0f * diff.array() * (1.0f - pass_.action.array().square())).matrix();
  actor.backward(pass_, dmu_, nullptr, nullptr, &gt_, &gp_);
  if (draws.empty()) return static_cast<double>(diff.squaredNorm());
  for (std::size_t i = 0; i < draws.size(); ++i) {
    nn::Actor<float>::Pass& p = draw_pass_[i];
    dmu_ = (2.0f * diff.array() * (1.0f - p.action.array().square())).matrix();
    draws[i].backward(p, dmu_, nullptr, nullptr, &draw_gt_, &draw_gp_);
    gt_ += draw_gt_;
    gp_ += draw_gp_;
  }
  const auto n = static_cast<float>(1 + draws.size());
  gt_ /= n;
  gp_ /= n;
  return static_cast<double>(diff.squaredNorm());
}

namespace {

float clip01(float v) { return std::clamp(v, 0.0f, 1.0f); }

// +1 / -1 from the gradient; where it is exactly zero, the direction the
// random start took (so every value moves by exactly eps unless clipped).
float step_sign(float g, float start_delta) {
  if (g > 0.0f) return 1.0f;
  if (g < 0.0f) return -1.0f;
  return start_delta >= 0.0f ? 1.0f : -1.0f;
}

}  // namespace

void FrameAttack::perturb(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws,
                          const float* frame_t, const float* frame_prev, const AttackOptions& o,
                          Rng& rng, float* adv_t, float* adv_prev) {
  if (!(o.eps >= 0.0 && o.eps <= 1.0)) throw std::invalid_argument("attack eps outside [0, 1]");
  const float eps = static_cast<float>(o.eps);
  x_t_ = Eigen::Map<const nn::Mat<float>>(frame_t, n_, 1);
  x_prev_ = Eigen::Map<const nn::Mat<float>>(frame_prev, n_, 1);
  band_forward(actor, draws, x_t_, x_prev_);
  clean_action_ = action_;

  nn::Mat<float> start_t(n_, 1), start_prev(n_, 1);
  for (int i = 0; i < n_; ++i) start_t(i) = static_cast<float>(rng.uniform(-o.eps, o.eps));
  for (int i = 0; i < n_; ++i) start_prev(i) = static_cast<float>(rng.uniform(-o.eps, o.eps));

  t_.resize(n_, 1);
  prev_.resize(n_, 1);
  if (o.method == AttackMethod::kRandomSign) {
    for (int i = 0; i < n_; ++i) {
      t_(i) = clip01(x_t_(i) + eps * step_sign(0.0f, start_t(i)));
      prev_(i) = clip01(x_prev_(i) + eps * step_sign(0.0f, start_prev(i)));
    }
  } else {
    t_ = (x_t_ + start_t).unaryExpr([](float v) { return clip01(v); });
    prev_ = (x_prev_ + start_prev).unaryExpr([](float v) { return clip01(v); });
    if (o.method == AttackMethod::kFgsm) {
      loss_and_gradient(actor, draws);
      for (int i = 0; i < n_; ++i) {
        t_(i) = clip01(x_t_(i) + eps * step_sign(gt_(i), start_t(i)));
        prev_(i) = clip01(x_prev_(i) + eps * step_sign(gp_(i), start_prev(i)));
      }
    } else {
      const float alpha = static_cast<float>(o.pgd_step_fraction) * eps;
      for (int k = 0; k < o.pgd_steps; ++k) {
        loss_and_gradient(actor, draws);
        for (int i = 0; i < n_; ++i) {
          const float lo_t = std::max(0.0f, x_t_(i) - eps), hi_t = std::min(1.0f, x_t_(i) + eps);
          const float lo_p = std::max(0.0f, x_prev_(i) - eps);
          const float hi_p = std::min(1.0f, x_prev_(i) + eps);
          t_(i) = std::clamp(t_(i) + alpha * step_sign(gt_(i), start_t(i)), lo_t, hi_t);
          prev_(i) = std::clamp(prev_(i) + alpha * step_sign(gp_(i), start_prev(i)), lo_p, hi_p);
        }
      }
    }
  }
  band_forward(actor, draws, t_, prev_);
  last_shift_ = static_cast<double>((action_ - clean_action_).squaredNorm());
  std::copy(t_.data(), t_.data() + n_, adv_t);
  std::copy(prev_.data(), prev_.data() + n_, adv_prev);
}

}  // namespace jezero::trainer
