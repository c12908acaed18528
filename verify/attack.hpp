#pragma once
// The attack the verifier applies to the frames both controllers see on an
// attacked episode: FGSM on the float agent flying the band (issue #5,
// trainer/attack_gradient.hpp; white box, the attacker knows the float
// networks), or a network-independent control: random sign noise of eps per
// pixel and channel, clipped to [0, 255]. FgsmFrames is the FGSM step on the
// camera's uint8 pair that the calibration and WCET input flights use too
// (verify/sim_calibration.hpp).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "nn/networks.hpp"
#include "trainer/attack_gradient.hpp"

namespace jezero::verify {

enum class AttackKind {
  kNone,
  kSignNoise,  // +-eps at random, independent of the networks
  kFgsm,       // trainer::FrameAttack, FGSM on the float actor (ClosedLoop applies it)
};

struct Attack {
  AttackKind kind = AttackKind::kNone;
  double eps_255 = 0.0;  // strength in 1/255 of the frame's range
  bool active() const { return kind != AttackKind::kNone && eps_255 > 0.0; }
};

std::string to_string(AttackKind k);
// "fgsm", "sign-noise" or "none"; throws std::invalid_argument otherwise.
AttackKind attack_kind_from_string(const std::string& s);

// Perturbs the frame pair (HWC RGB uint8) of one step in place for the
// network-independent kinds (kFgsm needs the actor: ClosedLoop).
// Deterministic in (episode_seed, step).
void attack_frames(const Attack& a, std::uint64_t episode_seed, int step,
                   std::vector<std::uint8_t>& frame_t, std::vector<std::uint8_t>& frame_prev);

// FGSM (trainer::FrameAttack, white box) on the camera's pair as the flight
// computer receives it: HWC RGB uint8 in, the attacked pair rounded back to
// uint8 in place (every value within eps of the clean one, in [0, 255]).
// The gradient's random start is drawn from a stream per (seed, step), so
// the attacked pair depends only on the actor, the pair, eps, seed and step.
// On an ensemble band (the actor and the draws flown beside it) the attack
// moves the mean action the band flies (trainer::FrameAttack's band loss).
// Reuses its buffers across calls.
class FgsmFrames {
 public:
  explicit FgsmFrames(int px);
  void attack(nn::Actor<float>& actor, double eps_255, std::uint64_t seed, int step,
              std::uint8_t* frame_t, std::uint8_t* frame_prev) {
    attack(actor, {}, eps_255, seed, step, frame_t, frame_prev);
  }
  void attack(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws, double eps_255,
              std::uint64_t seed, int step, std::uint8_t* frame_t, std::uint8_t* frame_prev);
  // |m(x') - m(x)|^2 of the last attack, m the band's mean action
  // (trainer::FrameAttack's).
  double last_action_shift() const { return fgsm_.last_action_shift(); }

 private:
  int px_;
  trainer::FrameAttack fgsm_;
  std::vector<float> chw_t_, chw_prev_, adv_t_, adv_prev_;
};

}  // namespace jezero::verify
