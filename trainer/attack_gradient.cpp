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

double FrameAttack::loss_and_gradient(nn::Actor<float>& actor) {
  actor.forward(t_, prev_, pass_);
  const nn::Mat<float> diff = pass_.action - clean_action_;
  // d|a - a0|^2 / dmu = 2 (a - a0) (1 - a^2)
  dmu_ = (2.0f * diff.array() * (1.0f - pass_.action.array().square())).matrix();
  actor.backward(pass_, dmu_, nullptr, nullptr, &gt_, &gp_);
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

void FrameAttack::perturb(nn::Actor<float>& actor, const float* frame_t, const float* frame_prev,
                          const AttackOptions& o, Rng& rng, float* adv_t, float* adv_prev) {
  if (!(o.eps >= 0.0 && o.eps <= 1.0)) throw std::invalid_argument("attack eps outside [0, 1]");
  const float eps = static_cast<float>(o.eps);
  x_t_ = Eigen::Map<const nn::Mat<float>>(frame_t, n_, 1);
  x_prev_ = Eigen::Map<const nn::Mat<float>>(frame_prev, n_, 1);
  actor.forward(x_t_, x_prev_, pass_);
  clean_action_ = pass_.action;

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
      loss_and_gradient(actor);
      for (int i = 0; i < n_; ++i) {
        t_(i) = clip01(x_t_(i) + eps * step_sign(gt_(i), start_t(i)));
        prev_(i) = clip01(x_prev_(i) + eps * step_sign(gp_(i), start_prev(i)));
      }
    } else {
      const float alpha = static_cast<float>(o.pgd_step_fraction) * eps;
      for (int k = 0; k < o.pgd_steps; ++k) {
        loss_and_gradient(actor);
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
  actor.forward(t_, prev_, pass_);
  last_shift_ = static_cast<double>((pass_.action - clean_action_).squaredNorm());
  std::copy(t_.data(), t_.data() + n_, adv_t);
  std::copy(prev_.data(), prev_.data() + n_, adv_prev);
}

}  // namespace jezero::trainer
