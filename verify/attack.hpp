#pragma once
// The attack the verifier applies to the frames both controllers see on an
// attacked episode: FGSM on the float agent flying the band (issue #5,
// trainer/attack_gradient.hpp; white box, the attacker knows the float
// networks), or the stand-in the code generator calibrates with: random sign
// noise of eps per pixel and channel, clipped to [0, 255]
// (codegen::with_sign_noise).
#include <cstdint>
#include <string>
#include <vector>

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

}  // namespace jezero::verify
