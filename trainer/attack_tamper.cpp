#include "trainer/attack_tamper.hpp"

#include <span>
#include <stdexcept>

#include "nn/frame_input.hpp"

namespace jezero::trainer {

AttackTamper::AttackTamper(BandActors& band, int px, AttackOptions options,
                           sim::TamperWindow window, std::uint64_t seed)
    : band_(&band),
      px_(px),
      options_(options),
      window_(window),
      rng_(seed),
      control_rng_(seed ^ 0xC0747201ULL),
      attack_(px),
      t_(static_cast<std::size_t>(3 * px * px)),
      prev_(t_.size()),
      adv_t_(t_.size()),
      adv_prev_(t_.size()) {
  band.check("AttackTamper");
}

void AttackTamper::tamper(const sim::LandingEnv& env, const sim::Observation& truth,
                          sim::Observation& seen) {
  attacked_last_ = window_.covers(env.steps());
  if (!attacked_last_) return;
  nn::frame_hwc_to_chw(truth.current.ptr<std::uint8_t>(), px_, t_.data());
  nn::frame_hwc_to_chw(truth.previous.ptr<std::uint8_t>(), px_, prev_.data());
  nn::Actor<float>& actor = band_->actor(env.agent());
  const std::span<nn::Actor<float>> draws = band_->draws(env.agent());
  if (controls_) {
    AttackOptions noise = options_;
    noise.method = AttackMethod::kRandomSign;
    attack_.perturb(actor, draws, t_.data(), prev_.data(), noise, control_rng_, adv_t_.data(),
                    adv_prev_.data());
    control_sum_ += attack_.last_action_shift();
  }
  attack_.perturb(actor, draws, t_.data(), prev_.data(), options_, rng_, adv_t_.data(),
                  adv_prev_.data());
  shift_sum_ += attack_.last_action_shift();
  ++frames_;
  nn::frame_chw_to_hwc(adv_t_.data(), px_, seen.current.ptr<std::uint8_t>());
  nn::frame_chw_to_hwc(adv_prev_.data(), px_, seen.previous.ptr<std::uint8_t>());
}

}  // namespace jezero::trainer
