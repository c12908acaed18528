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

namespace jezero::trainer {

class AttackTamper : public sim::CameraTamper {
 public:
  // actors[k - 1] is agent k (the attacker knows the networks: white box);
  // they must outlive the tamper.
  AttackTamper(std::vector<nn::Actor<float>>& actors, int px, AttackOptions options,
               sim::TamperWindow window, std::uint64_t seed);
  void tamper(const sim::LandingEnv& env, const sim::Observation& truth,
              sim::Observation& seen) override;
  // Whether the last tamper() changed the pair (the frame's attack flag).
  bool attacked_last() const { return attacked_last_; }
  const sim::TamperWindow& window() const { return window_; }

 private:
  std::vector<nn::Actor<float>>* actors_;
  int px_;
  AttackOptions options_;
  sim::TamperWindow window_;
  Rng rng_;
  FrameAttack attack_;
  std::vector<float> t_, prev_, adv_t_, adv_prev_;
  bool attacked_last_ = false;
};

}  // namespace jezero::trainer
