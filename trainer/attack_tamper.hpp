#pragma once
// A gradient attack as the simulator's camera being tampered with: inside
// its window it replaces the pair the active agent receives with the
// attack's pair (rounded back to the camera's uint8), outside it leaves the
// camera's frames alone.
#include <cstdint>
#include <vector>

#include "common/rng.hpp"
#include "nn/networks.hpp"
#include "sim/frame_attack.hpp"
#include "trainer/attack_gradient.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {

class AttackTamper : public sim::CameraTamper {
 public:
  // The attack moves the active band's mean action (agent k's network and
  // the draws flown beside it), what flies: the attacker knows every
  // network (white box). `band` must outlive the tamper.
  AttackTamper(BandActors& band, int px, AttackOptions options, sim::TamperWindow window,
               std::uint64_t seed);
  void tamper(const sim::LandingEnv& env, const sim::Observation& truth,
              sim::Observation& seen) override;
  // Whether the last tamper() changed the pair (the frame's attack flag).
  bool attacked_last() const { return attacked_last_; }
  const sim::TamperWindow& window() const { return window_; }
  // With controls on, every attacked pair is also perturbed by random +-eps
  // noise (not shown to the agent) to compare the action shifts.
  void measure_controls(bool on) { controls_ = on; }
  // Mean |a(x') - a(x)|^2 over the attacked frames so far, and of the
  // control (a: the band's mean action).
  double mean_action_shift() const { return frames_ > 0 ? shift_sum_ / frames_ : 0.0; }
  double mean_control_shift() const { return frames_ > 0 ? control_sum_ / frames_ : 0.0; }
  int attacked_frames() const { return frames_; }

 private:
  BandActors* band_;
  int px_;
  AttackOptions options_;
  sim::TamperWindow window_;
  Rng rng_;
  Rng control_rng_;  // its own stream: the attack's draws do not depend on the controls
  FrameAttack attack_;
  std::vector<float> t_, prev_, adv_t_, adv_prev_;
  bool attacked_last_ = false;
  bool controls_ = false;
  int frames_ = 0;
  double shift_sum_ = 0.0, control_sum_ = 0.0;
};

}  // namespace jezero::trainer
