#pragma once
// Gradient attacks on the frame pair an actor receives (paper Sec. 3.3):
// FGSM (Eq. 25) and PGD/BIM with a random start, plus random sign noise of
// the same size as the control. Frames are CHW floats in [0, 1]; every
// result is clipped to [0, 1] and stays within eps of the clean pair
// (L-infinity).
//
// The loss. The paper's L(theta, x, y) is a classifier's; an actor has no
// label, so the attack maximises how far the action moves from the clean
// one: L(x') = |tanh(mu(x')) - tanh(mu(x))|^2. Its gradient vanishes at
// x' = x, so the gradient is taken at a random start x + U(-eps, eps)
// (clipped); FGSM then steps from the clean x: x' = clip(x + eps sign(g)).
// Why not the critic's value of the perturbed action: our critic is
// asymmetric (it sees the true state, trainer/state_encoding.hpp) and exists
// only in training checkpoints, not in the bundle an attacker of the flight
// software would face; an attack through the actor alone needs only what
// flies. docs/attacks-and-detector.md has the measurements.
//
// An ensemble band (nn::AgentModel::ensemble) flies the mean of its
// networks' actions, so that mean is what the attack moves:
// L(x') = |m(x') - m(x)|^2 with m = mean_i tanh(mu_i), over the actor and
// its draws. Its gradient is the mean over the networks of each one's
// backward pass of the band's error, dL/dmu_i = 2 (m(x') - m(x))
// (1 - tanh(mu_i)^2), each through its own extractor: the exact gradient of
// the band's loss. Why not attack the actor alone: the draws' errors are
// partly independent, which is why the mean flies better, so a perturbation
// that moves the primary network may be averaged away; an attacker who
// knows the bundle knows every draw. With no draws every step is the
// single-actor computation, bit for bit.
#include <span>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "nn/networks.hpp"

namespace jezero::trainer {

enum class AttackMethod {
  kFgsm,        // one signed step of eps from the clean pair (gradient at a random start)
  kPgd,         // random start, pgd_steps signed steps of pgd_step_fraction * eps, projected
  kRandomSign,  // +-eps per value at random: noise of the attack's size, no gradient
};

AttackMethod attack_method_from_string(const std::string& s);  // "fgsm", "pgd", "random"
std::string to_string(AttackMethod m);

struct AttackOptions {
  AttackMethod method = AttackMethod::kFgsm;
  double eps = 0.0;                 // L-infinity radius, in [0, 1] units (eps_255 / 255)
  int pgd_steps = 10;               // PGD iterations
  double pgd_step_fraction = 0.25;  // PGD step as a fraction of eps
};

// Reuses its buffers across calls (one per flight).
class FrameAttack {
 public:
  explicit FrameAttack(int px);
  // Writes the perturbed pair into adv_t / adv_prev (3 px px floats each).
  void perturb(nn::Actor<float>& actor, const float* frame_t, const float* frame_prev,
               const AttackOptions& options, Rng& rng, float* adv_t, float* adv_prev) {
    perturb(actor, {}, frame_t, frame_prev, options, rng, adv_t, adv_prev);
  }
  // The same on the band of `actor` and the `draws` flown beside it (their
  // mean action, see above); no draws: the call above.
  void perturb(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws, const float* frame_t,
               const float* frame_prev, const AttackOptions& options, Rng& rng, float* adv_t,
               float* adv_prev);
  // |m(x') - m(x)|^2 of the last perturb (the attack's effect on the action
  // flown: the band's mean, tanh(mu) of the actor alone without draws).
  double last_action_shift() const { return last_shift_; }

 private:
  // The band's action at (t, prev) into action_ (the actor's pass_.action
  // itself without draws, so the single-actor path stays bit for bit).
  void band_forward(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws,
                    const nn::Mat<float>& t, const nn::Mat<float>& prev);
  // Action distance to clean_action_ at (t_, prev_) and its gradient in gt_, gp_.
  double loss_and_gradient(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws);
  int n_;
  nn::Mat<float> x_t_, x_prev_, t_, prev_, gt_, gp_, dmu_;
  nn::Mat<float> clean_action_, action_;
  nn::Mat<float> draw_gt_, draw_gp_;  // one draw's frame gradients
  nn::Actor<float>::Pass pass_;
  std::vector<nn::Actor<float>::Pass> draw_pass_;  // [i]: draws[i]'s
  double last_shift_ = 0.0;
};

}  // namespace jezero::trainer
